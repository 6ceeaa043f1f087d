/// @file
/// The modem driver's vehicle role: a ranging cycle every period_s, AcousticRange out, and the
/// relay of the vehicle's estimate in its pings.

#include <sbnav/msg/AcousticRangePubSubTypes.h>
#include <sbnav/msg/NavEstimatePubSubTypes.h>

#include <boost/asio/post.hpp>
#include <boost/asio/system_timer.hpp>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "modem_role.hpp"

namespace sbnav::drivers::evologics {
namespace {

namespace asio = boost::asio;

/// 1-sigma of the estimate's horizontal error along its worst direction: the square root of the
/// larger eigenvalue of the 2x2 position covariance. NaN when the covariance is not finite or
/// not positive semi-definite.
double worst_sigma_m(double xx_m2, double xy_m2, double yy_m2) {
  const double mean_m2 = 0.5 * (xx_m2 + yy_m2);
  const double half_diff_m2 = 0.5 * (xx_m2 - yy_m2);
  const double max_m2 = mean_m2 + std::sqrt(half_diff_m2 * half_diff_m2 + xy_m2 * xy_m2);
  const double min_m2 = mean_m2 - std::sqrt(half_diff_m2 * half_diff_m2 + xy_m2 * xy_m2);
  // Rounding may leave a singular covariance's smaller eigenvalue a hair below zero.
  if (!std::isfinite(max_m2) || min_m2 < -1e-9 * std::max(1.0, max_m2)) return kNaN;
  return std::sqrt(std::max(0.0, max_m2));
}

class VehicleRole final : public ModemRole {
 public:
  VehicleRole(const ModemConfig& cfg, runtime::dds::Participant& participant, ReportFailure report)
      : ModemRole(cfg, participant, std::move(report)),
        range_writer_(std::make_unique<runtime::dds::Writer<msg::AcousticRange, msg::AcousticRangePubSubType>>(
            participant, runtime::dds::topic_name(cfg.ns, cfg.vehicle, "range"))) {}

  void drop_readers() override { nav_reader_.reset(); }
  void release() override {
    nav_reader_.reset();
    range_writer_.reset();
  }
  void add_published(nlohmann::json& published) const override {
    if (range_writer_) published[range_writer_->topic()] = range_writer_->published();
  }

 protected:
  void on_activate() override {
    relay_nav_.reset();
    ranging_.emplace(cfg_.ranging, [this](std::string_view data) { return accept_reply(data); });
    cycle_timer_ = std::make_unique<asio::system_timer>(*io_);
    deadline_timer_ = std::make_unique<asio::system_timer>(*io_);
    if (!cfg_.relay_estimator.empty()) {
      nav_reader_ = std::make_unique<runtime::dds::Reader<msg::NavEstimate, msg::NavEstimatePubSubType>>(
          participant_, runtime::dds::topic_name(cfg_.ns, cfg_.vehicle, "nav"),
          [this](const msg::NavEstimate& n) {
            // Several estimators share the topic; only the named one is relayed.
            if (n.estimator().to_string() != cfg_.relay_estimator) return;
            asio::post(*io_, [this, n] { on_nav(n); });
          });
    }
  }

  void on_start() override {
    const std::int64_t period_ns = to_ns(cfg_.period_s);
    next_ping_ns_ = (utc_now_ns() / period_ns + 1) * period_ns;  // on the period's grid
    arm_cycle();
  }

  void on_stop() override {
    cycle_timer_->cancel();
    deadline_timer_->cancel();
  }

  void on_deactivate() override {
    cycle_timer_.reset();
    deadline_timer_.reset();
  }

  void on_event(const evologics::Event& ev) override { vehicle_event(ev); }

  void add_counters(std::map<std::string, std::uint64_t>& c) const override {
    ranging_->counters().for_each(
        [&](const char* n, std::uint64_t v) { c[std::string("cycle.") + n] = v; });
  }

  bool faulty() const override { return ranging_->counters().faulty() > 0; }

 private:
  void arm_cycle() {
    cycle_timer_->expires_at(at_ns(next_ping_ns_));
    cycle_timer_->async_wait([this](const boost::system::error_code& ec) {
      if (!ec && !stopping_) cycle();
    });
  }

  void cycle() {
    const std::int64_t period_ns = to_ns(cfg_.period_s);
    const std::int64_t due_ns = next_ping_ns_;
    // Never before the instant promised as next_ping_ns (the clock may lag the timer).
    const std::int64_t transmit_ns = std::max(utc_now_ns(), due_ns);
    next_ping_ns_ = due_ns + period_ns;
    while (next_ping_ns_ <= transmit_ns) next_ping_ns_ += period_ns;  // late: skip slots
    if (link_->connected()) {
      beacon_packet::Packet ping;
      ping.type = beacon_packet::MessageType::kPing;
      ping.time_ns = transmit_ns;
      if (!cfg_.relay_estimator.empty()) ping.estimate = relay_estimate(transmit_ns);
      beacon_packet::Encoded enc;
      if (ping.estimate) {
        try {
          current_ping_seq_ = sender_->next_sequence();
          enc = sender_->send(ping);
          ++counters_.estimates_sent;
        } catch (const std::invalid_argument&) {
          ++counters_.relay_invalid;  // relay_estimate() screens values; this is the backstop
          ping.estimate.reset();
        }
      }
      if (!ping.estimate) {
        current_ping_seq_ = sender_->next_sequence();
        enc = sender_->send(ping);
      }
      const std::string cmd = ranging_->start(transmit_ns, enc.view());
      // An overrun ended the previous cycle: no later ping than this one precedes it.
      publish_results(transmit_ns);
      write(cmd, ranging_->awaited_reply());
    } else {
      ++counters_.cycles_disconnected;
      CycleFailure f;
      f.transmit_ns = transmit_ns;
      publish_failed(f, next_ping_ns_);
    }
    arm_deadline();
    arm_cycle();
  }

  void vehicle_event(const evologics::Event& ev) {
    if (ev.kind == evologics::EventKind::kError || ev.kind == evologics::EventKind::kBusy)
      ++counters_.modem_refusals;
    const std::string out = ranging_->on_event(ev, utc_now_ns());
    if (!out.empty()) write(out, ranging_->awaited_reply());
    publish_results(next_ping_ns_);
    arm_deadline();
  }

  void arm_deadline() {
    const std::int64_t d = ranging_->deadline_ns();
    if (d == std::numeric_limits<std::int64_t>::max()) {
      deadline_timer_->cancel();
      return;
    }
    deadline_timer_->expires_at(at_ns(d));
    deadline_timer_->async_wait([this](const boost::system::error_code& ec) {
      if (ec || stopping_) return;
      ranging_->on_time(utc_now_ns());
      publish_results(next_ping_ns_);
      arm_deadline();
    });
  }

  bool accept_reply(std::string_view data) {
    beacon_packet::Packet pk;
    if (receiver_->accept(data, utc_now_ns(), pk) != beacon_packet::Verdict::kAccepted) return false;
    if (pk.type != beacon_packet::MessageType::kReply) {
      ++counters_.replies_wrong_type;
      return false;
    }
    if (pk.sender_id != cfg_.peer_address) {
      ++counters_.replies_wrong_sender;
      return false;
    }
    if (pk.ping_sequence != current_ping_seq_) {
      ++counters_.replies_wrong_ping;
      return false;
    }
    reply_ = pk;
    return true;
  }

  void on_nav(const msg::NavEstimate& n) {
    ++counters_.relay_nav_received;
    if (relay_nav_ && n.stamp_ns() < relay_nav_->stamp_ns()) {
      ++counters_.relay_nav_older;
      return;
    }
    relay_nav_ = n;
  }

  /// The held estimate as a packet block for a ping sent at `transmit_ns`, or nothing
  /// (counted: none yet, stale, uninitialised or not representable).
  std::optional<beacon_packet::Estimate> relay_estimate(std::int64_t transmit_ns) {
    if (!relay_nav_) {
      ++counters_.relay_no_estimate;
      return std::nullopt;
    }
    const msg::NavEstimate& n = *relay_nav_;
    const std::int64_t max_age_ns = to_ns(cfg_.relay_max_age_s);
    const std::int64_t age_ns = transmit_ns - n.stamp_ns();
    if (max_age_ns > 0 && (age_ns > max_age_ns || age_ns < -max_age_ns)) {
      ++counters_.relay_stale;
      return std::nullopt;
    }
    beacon_packet::Estimate e;
    e.stamp_ns = n.stamp_ns();
    // The estimator works in the local frame the ranges' beacon positions are given in (this
    // driver's datum); its own lat/lon only when it has no local position.
    if (std::isfinite(n.x_m()) && std::isfinite(n.y_m())) {
      const Geodetic g = frame_->to_geodetic_2d({n.x_m(), n.y_m()});
      e.lat_deg = g.lat_deg;
      e.lon_deg = g.lon_deg;
    } else {
      e.lat_deg = n.lat_deg();
      e.lon_deg = n.lon_deg();
    }
    if (!n.initialised() || !(std::fabs(e.lat_deg) <= 90.0) || !(std::fabs(e.lon_deg) <= 180.0)) {
      ++counters_.relay_invalid;
      return std::nullopt;
    }
    // The block's depth is unsigned: a sensor reading above the surface is sent as 0.
    e.depth_m = std::isfinite(n.depth_m()) ? std::max(0.0, n.depth_m()) : kNaN;
    e.sigma_h_m = worst_sigma_m(n.cov_xx_m2(), n.cov_xy_m2(), n.cov_yy_m2());
    return e;
  }

  struct CycleFailure {
    std::int64_t transmit_ns = 0;
  };

  void publish_results(std::int64_t next_ping_ns) {
    for (const auto& r : ranging_->take_results()) {
      if (!r.measured()) {
        publish_failed(CycleFailure{r.transmit_ns}, next_ping_ns);
        continue;
      }
      if (!reply_ || !(reply_->flags & beacon_packet::flags::kPositionValid)) {
        ++counters_.reply_position_invalid;
        publish_failed(CycleFailure{r.transmit_ns}, next_ping_ns);
        continue;
      }
      msg::AcousticRange m;
      m.stamp_ns(r.stamp_ns);
      m.transmit_ns(r.transmit_ns);
      m.next_ping_ns(next_ping_ns);
      m.beacon_id(cfg_.beacon_id);
      m.status(0);
      const Eigen::Vector2d xy = frame_->to_local_2d(reply_->lat_deg, reply_->lon_deg);
      m.beacon_x_m(xy.x());
      m.beacon_y_m(xy.y());
      m.beacon_z_m(std::isfinite(reply_->depth_m) ? reply_->depth_m : 0.0);
      m.beacon_sigma_m(reply_->accuracy_m);
      m.travel_time_s(r.travel_time_s);
      m.two_way(false);
      m.sound_speed_mps(cfg_.sound_speed_mps);
      m.range_m(r.range_m);
      reply_.reset();
      if (send(*range_writer_, m)) ++counters_.ranges_published;
    }
  }

  void publish_failed(const CycleFailure& f, std::int64_t next_ping_ns) {
    msg::AcousticRange m;
    m.stamp_ns(f.transmit_ns);
    m.transmit_ns(f.transmit_ns);
    m.next_ping_ns(next_ping_ns);
    m.beacon_id(cfg_.beacon_id);
    m.status(1);
    m.beacon_x_m(kNaN);
    m.beacon_y_m(kNaN);
    m.beacon_z_m(kNaN);
    m.beacon_sigma_m(kNaN);
    m.travel_time_s(kNaN);
    m.two_way(false);
    m.sound_speed_mps(cfg_.sound_speed_mps);
    m.range_m(kNaN);
    reply_.reset();
    if (send(*range_writer_, m)) ++counters_.failed_published;
  }

  std::unique_ptr<runtime::dds::Writer<msg::AcousticRange, msg::AcousticRangePubSubType>> range_writer_;
  std::unique_ptr<runtime::dds::Reader<msg::NavEstimate, msg::NavEstimatePubSubType>> nav_reader_;
  std::unique_ptr<asio::system_timer> cycle_timer_, deadline_timer_;
  std::optional<evologics::RangingCycle> ranging_;
  std::optional<beacon_packet::Packet> reply_;
  std::optional<msg::NavEstimate> relay_nav_;
  std::uint32_t current_ping_seq_ = 0;
  std::int64_t next_ping_ns_ = 0;
};

}  // namespace

std::unique_ptr<ModemRole> make_vehicle_role(const ModemConfig& cfg, runtime::dds::Participant& participant,
                                             ModemRole::ReportFailure report) {
  return std::make_unique<VehicleRole>(cfg, participant, std::move(report));
}

}  // namespace sbnav::drivers::evologics
