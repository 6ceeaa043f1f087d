#include "modem_component.hpp"

#include <sbnav/msg/AcousticRangePubSubTypes.h>
#include <sbnav/msg/GnssFixPubSubTypes.h>
#include <sbnav/msg/NavEstimatePubSubTypes.h>

#include <atomic>
#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/system_timer.hpp>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <thread>

#include "sbnav/beacon_packet/packet.hpp"
#include "sbnav/driver_io/device_link.hpp"
#include "sbnav/evologics/decoder.hpp"
#include "sbnav/evologics/encoder.hpp"
#include "sbnav/evologics/ranging.hpp"
#include "sbnav/modem_evologics/local_frame.hpp"
#include "sbnav/modem_evologics/position_history.hpp"
#include "sbnav/runtime/dds.hpp"
#include "sbnav/runtime/health.hpp"

namespace sbnav::modem {
namespace {

namespace asio = boost::asio;
using SysClock = std::chrono::system_clock;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::int64_t utc_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(SysClock::now().time_since_epoch())
      .count();
}

SysClock::time_point at_ns(std::int64_t ns) {
  return SysClock::time_point(
      std::chrono::duration_cast<SysClock::duration>(std::chrono::nanoseconds(ns)));
}

std::int64_t to_ns(double s) { return static_cast<std::int64_t>(std::llround(s * 1e9)); }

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

/// What the component counts itself (the parsers count the rest).
struct RoleCounters {
  std::uint64_t cycles_disconnected = 0;   ///< vehicle: a cycle due while the modem was away
  std::uint64_t replies_wrong_type = 0;    ///< authentic packet that is not a reply (or ping)
  std::uint64_t replies_wrong_sender = 0;  ///< authentic, from another sender id
  std::uint64_t replies_wrong_ping = 0;    ///< authentic reply to another ping
  std::uint64_t reply_position_invalid = 0;
  std::uint64_t ranges_published = 0;
  std::uint64_t failed_published = 0;
  std::uint64_t pings_answered = 0;       ///< beacon
  std::uint64_t replies_no_position = 0;  ///< beacon: no fix around the ping's arrival
  std::uint64_t foreign_messages = 0;     ///< beacon: instant messages from other addresses
  std::uint64_t modem_refusals = 0;       ///< ERROR / BUSY answers
  std::uint64_t gnss_fixes = 0;
  std::uint64_t gnss_rejected = 0;        ///< non-finite, no fix, or not newer than the last
  std::uint64_t estimates_received = 0;   ///< relay blocks in accepted pings
  std::uint64_t estimates_published = 0;  ///< beacon: relay blocks published on nav_relay
  std::uint64_t estimates_sent = 0;       ///< vehicle: pings that carried the estimate
  std::uint64_t relay_nav_received = 0;   ///< vehicle: NavEstimate of relay_estimator
  std::uint64_t relay_nav_older = 0;      ///< vehicle: NavEstimate older than the one held
  std::uint64_t relay_no_estimate = 0;    ///< vehicle: pings sent before any estimate came
  std::uint64_t relay_stale = 0;          ///< vehicle: estimate beyond relay_max_age_s, not sent
  std::uint64_t relay_invalid = 0;        ///< vehicle: uninitialised or unencodable, not sent

  template <typename F>
  void for_each(F&& f) const {
    f("cycles_disconnected", cycles_disconnected);
    f("replies_wrong_type", replies_wrong_type);
    f("replies_wrong_sender", replies_wrong_sender);
    f("replies_wrong_ping", replies_wrong_ping);
    f("reply_position_invalid", reply_position_invalid);
    f("ranges_published", ranges_published);
    f("failed_published", failed_published);
    f("pings_answered", pings_answered);
    f("replies_no_position", replies_no_position);
    f("foreign_messages", foreign_messages);
    f("modem_refusals", modem_refusals);
    f("gnss_fixes", gnss_fixes);
    f("gnss_rejected", gnss_rejected);
    f("estimates_received", estimates_received);
    f("estimates_published", estimates_published);
    f("estimates_sent", estimates_sent);
    f("relay_nav_received", relay_nav_received);
    f("relay_nav_older", relay_nav_older);
    f("relay_no_estimate", relay_no_estimate);
    f("relay_stale", relay_stale);
    f("relay_invalid", relay_invalid);
  }
};

class ModemComponent : public rt::Component {
 public:
  ModemComponent() : Component("modem") {}

 protected:
  void on_configure(rt::Params& p) override {
    role_ = p.string("role", "vehicle",
                     "vehicle (AUV: pings every period_s, publishes AcousticRange) or beacon "
                     "(ASV: answers pings with its position from GnssFix)");
    if (role_ != "vehicle" && role_ != "beacon")
      throw rt::ParamError(p.source() + ": role must be vehicle or beacon, not '" + role_ + "'");
    vehicle_role_ = role_ == "vehicle";
    link_cfg_.host = p.string("host", "127.0.0.1", "modem TCP host (ignored with device)");
    link_cfg_.port = static_cast<int>(p.integer("port", 9200, 1, 65535, "modem TCP port"));
    link_cfg_.device = p.string("device", "", "serial device instead of TCP (e.g. /dev/ttyUSB0)");
    link_cfg_.baud = static_cast<unsigned>(
        p.integer("baud", 19200, 1200, 4'000'000, "serial baud rate (with device)"));
    link_cfg_.backoff_initial_s =
        p.number("backoff_initial_s", 0.5, "s", 0.01, 600.0, "first reconnect delay");
    link_cfg_.backoff_max_s =
        p.number("backoff_max_s", 10.0, "s", 0.01, 3600.0, "longest reconnect delay (doubling)");
    link_cfg_.connect_timeout_s =
        p.number("connect_timeout_s", 5.0, "s", 0.01, 600.0, "TCP connect timeout");
    link_cfg_.dead_peer_timeout_s =
        p.number("dead_peer_timeout_s", 10.0, "s", 0.0, 86400.0,
                 "TCP: drop and reconnect a connection whose bytes stay unacknowledged (or "
                 "whose keepalive probes go unanswered) this long; 0: off, else at least 1");
    if (link_cfg_.dead_peer_timeout_s > 0.0 && link_cfg_.dead_peer_timeout_s < 1.0)
      throw rt::ParamError(p.source() + ": dead_peer_timeout_s must be 0 (off) or at least 1 s");
    if (link_cfg_.backoff_max_s < link_cfg_.backoff_initial_s)
      throw rt::ParamError(p.source() + ": backoff_max_s < backoff_initial_s");
    vehicle_ = p.string("vehicle", "", "own vehicle name (topic prefix)", true);
    ns_ = p.string("ns", "", "topic namespace");
    own_address_ = static_cast<int>(p.integer("own_address", 1, 1, 254, "own acoustic address"));
    peer_address_ = static_cast<int>(
        p.integer("peer_address", 2, 1, 254, "acoustic address of the other modem"));
    if (own_address_ == peer_address_)
      throw rt::ParamError(p.source() + ": own_address equals peer_address");
    beacon_id_ = static_cast<int>(
        p.integer("beacon_id", 1, 0, 1'000'000, "AcousticRange.beacon_id of the ranges"));
    period_s_ = p.number("period_s", 10.0, "s", 0.05, 3600.0, "ranging cycle (vehicle role)");
    sound_speed_mps_ = p.number("sound_speed_mps", 1500.0, "m/s", 1300.0, 1700.0,
                                "sound speed that turns travel time into range");
    const std::string unit =
        p.string("time_unit", "us", "unit of the modem's AT?T answer: us or ms");
    if (unit != "us" && unit != "ms")
      throw rt::ParamError(p.source() + ": time_unit must be us or ms, not '" + unit + "'");
    reply_timeout_s_ = p.number("reply_timeout_s", 5.0, "s", 0.01, 3600.0,
                                "from the ping to the beacon's reply; at most period_s");
    if (vehicle_role_ && reply_timeout_s_ > period_s_)
      throw rt::ParamError(p.source() + ": reply_timeout_s must not exceed period_s");
    const double query_timeout_s =
        p.number("query_timeout_s", 2.0, "s", 0.01, 600.0, "from AT?T to its answer");
    const double max_range_m =
        p.number("max_range_m", 10000.0, "m", 1.0, 100000.0, "longer ranges are implausible");
    const std::string psk = p.string(
        "psk_hex", "", "pre-shared key of the beacon packets, hex, at least 16 bytes", true);
    try {
      key_.emplace(beacon::Key::from_hex(psk));
    } catch (const std::invalid_argument& e) {
      throw rt::ParamError(p.source() + ": psk_hex: " + e.what());
    }
    beacon_vehicle_ =
        p.string("beacon_vehicle", "", "beacon role: the vehicle whose GnssFix gives the position",
                 !vehicle_role_);
    datum_.lat_deg = p.number("datum_lat_deg", 0.0, "deg", -89.0, 89.0,
                              "latitude of the local NED origin (both roles: the same)");
    datum_.lon_deg =
        p.number("datum_lon_deg", 0.0, "deg", -180.0, 180.0, "longitude of the local NED origin");
    transducer_depth_m_ = p.number("transducer_depth_m", 0.0, "m", -100.0, 12000.0,
                                   "beacon role: depth of the beacon's transducer");
    max_extrapolation_s_ = p.number("max_extrapolation_s", 2.0, "s", 0.0, 60.0,
                                    "beacon role: how far beyond the last fix to extrapolate");
    max_packet_age_s_ = p.number("max_packet_age_s", 60.0, "s", 0.0, 86400.0,
                                 "refuse packets older than this (sender clock); 0: no check");
    relay_estimator_ = p.string("relay_estimator", "",
                                "vehicle role: the estimator (NavEstimate.estimator on "
                                "rt/sbnav/[ns/]<vehicle>/nav, e.g. ekf) whose latest estimate "
                                "each ping carries; empty: pings carry none");
    relay_max_age_s_ =
        p.number("relay_max_age_s", 60.0, "s", 0.0, 86400.0,
                 "vehicle role: an estimate stamped more than this before (or after) the ping "
                 "is not sent; 0: no check");
    relay_vehicle_ = p.string("relay_vehicle", "",
                              "beacon role: the AUV whose relayed estimates are published on "
                              "rt/sbnav/[ns/]<relay_vehicle>/nav_relay; empty: only counted");
    if (!vehicle_role_ && !relay_estimator_.empty())
      throw rt::ParamError(p.source() +
                           ": relay_estimator is a vehicle-role parameter (the beacon relays with "
                           "relay_vehicle)");
    if (vehicle_role_ && !relay_vehicle_.empty())
      throw rt::ParamError(p.source() +
                           ": relay_vehicle is a beacon-role parameter (the vehicle sends with "
                           "relay_estimator)");
    if (relay_estimator_.size() > kEstimatorNameMax)
      throw rt::ParamError(p.source() + ": relay_estimator longer than " +
                           std::to_string(kEstimatorNameMax) +
                           " characters (NavEstimate.estimator is string<32>)");
    data_mode_ = p.boolean("data_mode", true, "the modem is in data mode (+++ framing)");
    stats_file_ = p.string("stats_file", "", "where to write counters at deactivation (JSON)");
    health_period_s_ =
        p.number("health_period_s", 1.0, "s", 0.01, 3600.0, "Health publication period");

    framing_.data_mode = data_mode_;
    framing_.eol =
        link_cfg_.device.empty() ? evologics::LineEnding::kLf : evologics::LineEnding::kCr;
    dec_cfg_.data_mode = data_mode_;
    dec_cfg_.propagation_time_unit =
        unit == "ms" ? evologics::TimeUnit::kMilliseconds : evologics::TimeUnit::kMicroseconds;
    ranging_cfg_.beacon_address = peer_address_;
    ranging_cfg_.sound_speed_mps = sound_speed_mps_;
    ranging_cfg_.cycle_timeout_ns = to_ns(reply_timeout_s_);
    ranging_cfg_.query_timeout_ns = to_ns(query_timeout_s);
    ranging_cfg_.max_range_m = max_range_m;
    ranging_cfg_.framing = framing_;

    const std::string who = (ns_.empty() ? "" : ns_ + "/") + vehicle_;
    participant_ = std::make_unique<rt::Participant>("modem_" + role_ + "_" + who);
    health_ = std::make_unique<rt::HealthPublisher>(*participant_, "modem/" + who);
    if (vehicle_role_)
      range_writer_ =
          std::make_unique<rt::Writer<msg::AcousticRange, msg::AcousticRangePubSubType>>(
              *participant_, rt::topic_name(ns_, vehicle_, "range"));
    if (!vehicle_role_ && !relay_vehicle_.empty())
      relay_writer_ = std::make_unique<rt::Writer<msg::NavEstimate, msg::NavEstimatePubSubType>>(
          *participant_, rt::topic_name(ns_, relay_vehicle_, "nav_relay"));
  }

  void on_activate() override {
    stop_flag_ = false;
    stopping_ = false;
    io_ = std::make_unique<asio::io_context>();
    work_.emplace(io_->get_executor());
    frame_.emplace(datum_);
    decoder_.emplace(dec_cfg_);
    beacon::ReceiverConfig rc;
    rc.max_age_ns = to_ns(max_packet_age_s_);
    rc.max_future_ns = to_ns(max_packet_age_s_);
    receiver_.emplace(*key_, rc);
    // Sequences must keep increasing across restarts: seeded from the UTC clock (seconds).
    sender_.emplace(*key_, static_cast<std::uint8_t>(own_address_),
                    static_cast<std::uint32_t>(utc_now_ns() / 1'000'000'000));
    history_.emplace(256, to_ns(max_extrapolation_s_));
    relay_nav_.reset();
    if (vehicle_role_) {
      ranging_.emplace(ranging_cfg_, [this](std::string_view data) { return accept_reply(data); });
      cycle_timer_ = std::make_unique<asio::system_timer>(*io_);
      deadline_timer_ = std::make_unique<asio::system_timer>(*io_);
    }
    health_timer_ = std::make_unique<asio::steady_timer>(*io_);
    link_ = std::make_unique<driver_io::DeviceLink>(
        *io_, link_cfg_, [this](std::string_view b) { on_bytes(b); },
        [this](bool up) { on_link(up); });
    if (!vehicle_role_) {
      gnss_reader_ = std::make_unique<rt::Reader<msg::GnssFix, msg::GnssFixPubSubType>>(
          *participant_, rt::topic_name(ns_, beacon_vehicle_, "gnss"),
          [this](const msg::GnssFix& f) { asio::post(*io_, [this, f] { on_gnss(f); }); });
    }
    if (vehicle_role_ && !relay_estimator_.empty()) {
      nav_reader_ = std::make_unique<rt::Reader<msg::NavEstimate, msg::NavEstimatePubSubType>>(
          *participant_, rt::topic_name(ns_, vehicle_, "nav"), [this](const msg::NavEstimate& n) {
            // Several estimators share the topic; only the named one is relayed.
            if (n.estimator().to_string() != relay_estimator_) return;
            asio::post(*io_, [this, n] { on_nav(n); });
          });
    }
    asio::post(*io_, [this] {
      link_->start();
      if (vehicle_role_) {
        const std::int64_t period_ns = to_ns(period_s_);
        next_ping_ns_ = (utc_now_ns() / period_ns + 1) * period_ns;  // on the period's grid
        arm_cycle();
      }
      health_tick();
    });
    thread_ = std::thread([this] {
      try {
        io_->run();
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(failure_mutex_);
        failure_ = std::string("modem: ") + e.what();
      }
    });
  }

  void on_deactivate() override {
    gnss_reader_.reset();
    nav_reader_.reset();
    stop_flag_ = true;
    if (io_) {
      asio::post(*io_, [this] {
        stopping_ = true;  // handlers that completed before the cancels must not re-arm
        link_->stop();
        if (cycle_timer_) cycle_timer_->cancel();
        if (deadline_timer_) deadline_timer_->cancel();
        health_timer_->cancel();
        publish_health();
        work_.reset();
      });
      if (thread_.joinable()) thread_.join();
    }
    write_stats();
    link_.reset();
    cycle_timer_.reset();
    deadline_timer_.reset();
    health_timer_.reset();
    io_.reset();
  }

  void on_release() override {
    gnss_reader_.reset();
    nav_reader_.reset();
    range_writer_.reset();
    relay_writer_.reset();
    health_.reset();
    participant_.reset();
  }

  std::string failure() const override {
    std::lock_guard<std::mutex> lock(failure_mutex_);
    return failure_;
  }

 private:
  // --- both roles -------------------------------------------------------------------------

  void on_link(bool up) {
    decoder_->reset();  // a half frame of the old connection is no prefix of the new one
    if (up) ++link_ups_;
  }

  void on_bytes(std::string_view bytes) {
    decoder_->feed(bytes, [this](const evologics::Event& ev) {
      if (vehicle_role_) {
        vehicle_event(ev);
      } else {
        beacon_event(ev);
      }
    });
  }

  void write(const std::string& bytes, std::string_view awaited) {
    if (!link_->write(bytes)) return;
    if (!data_mode_ && !awaited.empty()) decoder_->expect_reply(awaited);
  }

  // --- vehicle role -------------------------------------------------------------------------

  void arm_cycle() {
    cycle_timer_->expires_at(at_ns(next_ping_ns_));
    cycle_timer_->async_wait([this](const boost::system::error_code& ec) {
      if (!ec && !stopping_) cycle();
    });
  }

  void cycle() {
    const std::int64_t period_ns = to_ns(period_s_);
    const std::int64_t due_ns = next_ping_ns_;
    // Never before the instant promised as next_ping_ns (the clock may lag the timer).
    const std::int64_t transmit_ns = std::max(utc_now_ns(), due_ns);
    next_ping_ns_ = due_ns + period_ns;
    while (next_ping_ns_ <= transmit_ns) next_ping_ns_ += period_ns;  // late: skip slots
    if (link_->connected()) {
      beacon::Packet ping;
      ping.type = beacon::MessageType::kPing;
      ping.time_ns = transmit_ns;
      if (!relay_estimator_.empty()) ping.estimate = relay_estimate(transmit_ns);
      beacon::Encoded enc;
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
    beacon::Packet pk;
    if (receiver_->accept(data, utc_now_ns(), pk) != beacon::Verdict::kAccepted) return false;
    if (pk.type != beacon::MessageType::kReply) {
      ++counters_.replies_wrong_type;
      return false;
    }
    if (pk.sender_id != peer_address_) {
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
  std::optional<beacon::Estimate> relay_estimate(std::int64_t transmit_ns) {
    if (!relay_nav_) {
      ++counters_.relay_no_estimate;
      return std::nullopt;
    }
    const msg::NavEstimate& n = *relay_nav_;
    const std::int64_t max_age_ns = to_ns(relay_max_age_s_);
    const std::int64_t age_ns = transmit_ns - n.stamp_ns();
    if (max_age_ns > 0 && (age_ns > max_age_ns || age_ns < -max_age_ns)) {
      ++counters_.relay_stale;
      return std::nullopt;
    }
    beacon::Estimate e;
    e.stamp_ns = n.stamp_ns();
    // The estimator works in the local frame the ranges' beacon positions are given in (this
    // driver's datum); its own lat/lon only when it has no local position.
    if (std::isfinite(n.x_m()) && std::isfinite(n.y_m())) {
      frame_->to_geodetic(n.x_m(), n.y_m(), e.lat_deg, e.lon_deg);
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
      if (!reply_ || !(reply_->flags & beacon::flags::kPositionValid)) {
        ++counters_.reply_position_invalid;
        publish_failed(CycleFailure{r.transmit_ns}, next_ping_ns);
        continue;
      }
      msg::AcousticRange m;
      m.stamp_ns(r.stamp_ns);
      m.transmit_ns(r.transmit_ns);
      m.next_ping_ns(next_ping_ns);
      m.beacon_id(beacon_id_);
      m.status(0);
      double x_m = 0.0, y_m = 0.0;
      frame_->to_local(reply_->lat_deg, reply_->lon_deg, x_m, y_m);
      m.beacon_x_m(x_m);
      m.beacon_y_m(y_m);
      m.beacon_z_m(std::isfinite(reply_->depth_m) ? reply_->depth_m : 0.0);
      m.beacon_sigma_m(reply_->accuracy_m);
      m.travel_time_s(r.travel_time_s);
      m.two_way(false);
      m.sound_speed_mps(sound_speed_mps_);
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
    m.beacon_id(beacon_id_);
    m.status(1);
    m.beacon_x_m(kNaN);
    m.beacon_y_m(kNaN);
    m.beacon_z_m(kNaN);
    m.beacon_sigma_m(kNaN);
    m.travel_time_s(kNaN);
    m.two_way(false);
    m.sound_speed_mps(sound_speed_mps_);
    m.range_m(kNaN);
    reply_.reset();
    if (send(*range_writer_, m)) ++counters_.failed_published;
  }

  template <class W, class M>
  bool send(W& writer, const M& m) {
    try {
      writer.write(m, &stop_flag_);
      return true;
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> lock(failure_mutex_);
      if (!stop_flag_) failure_ = std::string("modem: ") + e.what();
      return false;
    }
  }

  // --- beacon role --------------------------------------------------------------------------

  void on_gnss(const msg::GnssFix& f) {
    Fix fix;
    fix.stamp_ns = f.stamp_ns();
    if (std::isfinite(f.lat_deg()) && std::isfinite(f.lon_deg())) {
      frame_->to_local(f.lat_deg(), f.lon_deg(), fix.x_m, fix.y_m);
    } else {
      fix.x_m = f.x_m();  // simulated fixes have no geodetic datum: local NED only
      fix.y_m = f.y_m();
    }
    fix.z_m = transducer_depth_m_;
    fix.sigma_h_m = f.sigma_h_m();
    fix.differential = f.fix_type() >= 4;
    if (!std::isfinite(fix.x_m) || !std::isfinite(fix.y_m) || f.fix_type() < 2 ||
        !history_->add(fix)) {
      ++counters_.gnss_rejected;
      return;
    }
    ++counters_.gnss_fixes;
  }

  void beacon_event(const evologics::Event& ev) {
    using evologics::EventKind;
    if (ev.kind == EventKind::kError || ev.kind == EventKind::kBusy) {
      ++counters_.modem_refusals;
      return;
    }
    if (ev.kind != EventKind::kRecvIm && ev.kind != EventKind::kRecvIms) return;
    const std::int64_t now_ns = utc_now_ns();
    if (ev.im.source != peer_address_) {
      ++counters_.foreign_messages;
      return;
    }
    beacon::Packet ping;
    if (receiver_->accept(ev.im.data, now_ns, ping) != beacon::Verdict::kAccepted) return;
    if (ping.type != beacon::MessageType::kPing) {
      ++counters_.replies_wrong_type;
      return;
    }
    // The message is reported once received whole: its first sound arrived `duration` earlier.
    const std::int64_t arrival_ns = now_ns - ev.im.duration_us * 1000;
    beacon::Packet reply;
    reply.type = beacon::MessageType::kReply;
    reply.time_ns = arrival_ns;
    reply.ping_sequence = ping.sequence;
    if (const auto pos = history_->at(arrival_ns)) {
      reply.flags = beacon::flags::kPositionValid;
      if (pos->extrapolated) reply.flags |= beacon::flags::kExtrapolated;
      if (pos->fix.differential) reply.flags |= beacon::flags::kDifferential;
      frame_->to_geodetic(pos->fix.x_m, pos->fix.y_m, reply.lat_deg, reply.lon_deg);
      reply.depth_m = pos->fix.z_m;
      reply.accuracy_m = std::isfinite(pos->fix.sigma_h_m) ? pos->fix.sigma_h_m : kNaN;
    } else {
      ++counters_.replies_no_position;  // answered anyway: the vehicle ends its cycle now
    }
    const beacon::Encoded enc = sender_->send(reply);
    write(evologics::encode_send_im(peer_address_, enc.view(), false, framing_), "AT*SENDIM");
    ++counters_.pings_answered;
    // After the reply: the vehicle's cycle waits for it, the surface does not.
    if (ping.estimate) {
      ++counters_.estimates_received;
      publish_relay(*ping.estimate);
    }
  }

  /// The relayed estimate as NavEstimate in the local frame; the packet has no estimator name
  /// and no filter counters, so estimator is "relay" and the counters 0.
  void publish_relay(const beacon::Estimate& e) {
    if (!relay_writer_) return;  // relay_vehicle empty: counted only
    msg::NavEstimate m;
    m.stamp_ns(e.stamp_ns);
    m.estimator("relay");
    double x_m = 0.0, y_m = 0.0;
    frame_->to_local(e.lat_deg, e.lon_deg, x_m, y_m);
    m.x_m(x_m);
    m.y_m(y_m);
    m.lat_deg(e.lat_deg);
    m.lon_deg(e.lon_deg);
    m.depth_m(e.depth_m);
    const double var_m2 = e.sigma_h_m * e.sigma_h_m;  // NaN when unknown
    m.cov_xx_m2(var_m2);
    m.cov_xy_m2(std::isfinite(var_m2) ? 0.0 : kNaN);
    m.cov_yy_m2(var_m2);
    m.n_eff(0.0);
    m.initialised(true);
    m.ranges_accepted(0);
    m.ranges_rejected(0);
    if (send(*relay_writer_, m)) ++counters_.estimates_published;
  }

  // --- health -------------------------------------------------------------------------------

  std::map<std::string, std::uint64_t> all_counters() const {
    std::map<std::string, std::uint64_t> c;
    decoder_->counters().for_each(
        [&](const char* n, std::uint64_t v) { c[std::string("dec.") + n] = v; });
    receiver_->counters().for_each(
        [&](const char* n, std::uint64_t v) { c[std::string("pkt.") + n] = v; });
    link_->counters().for_each(
        [&](const char* n, std::uint64_t v) { c[std::string("link.") + n] = v; });
    if (ranging_)
      ranging_->counters().for_each(
          [&](const char* n, std::uint64_t v) { c[std::string("cycle.") + n] = v; });
    counters_.for_each([&](const char* n, std::uint64_t v) { c[n] = v; });
    c["link.connected"] = link_->connected() ? 1 : 0;
    c["link.backoff_ms"] = static_cast<std::uint64_t>(link_->backoff_s() * 1000.0);
    return c;
  }

  void health_tick() {
    publish_health();
    health_timer_->expires_after(std::chrono::nanoseconds(to_ns(health_period_s_)));
    health_timer_->async_wait([this](const boost::system::error_code& ec) {
      if (!ec && !stopping_) health_tick();
    });
  }

  void publish_health() {
    const auto c = all_counters();
    const auto& d = decoder_->counters();
    const auto& k = receiver_->counters();
    const std::uint64_t rejected =
        d.stray_bytes + d.discarded_bytes + d.unknown + k.bad_length + k.bad_version + k.bad_mac +
        k.bad_type + k.bad_field + k.replayed + k.stale + k.future + counters_.replies_wrong_type +
        counters_.replies_wrong_sender + counters_.replies_wrong_ping + counters_.gnss_rejected +
        counters_.relay_nav_older + counters_.relay_stale + counters_.relay_invalid;
    rt::HealthState state = rt::HealthState::kNormal;
    std::string why;
    if (!link_->connected()) {
      state = link_->counters().connects == 0 && link_->last_error().empty()
                  ? rt::HealthState::kBoot
                  : rt::HealthState::kError;
      why = "modem " + link_->endpoint() + " not connected" +
            (link_->last_error().empty() ? "" : ": " + link_->last_error()) + "; retry in " +
            std::to_string(link_->backoff_s()) + " s";
    } else if (rejected > 0 || (ranging_ && ranging_->counters().faulty() > 0)) {
      state = rt::HealthState::kDegraded;
      why = "rejected input or faulty cycles, see counters";
    }
    try {
      health_->publish(state, c, why);
    } catch (const std::exception&) {
      // health is best effort; the next period tries again
    }
  }

  void write_stats() {
    if (stats_file_.empty() || !decoder_) return;
    nlohmann::json j;
    j["component"] = name();
    j["role"] = role_;
    j["counters"] = all_counters();
    if (range_writer_) j["published"][range_writer_->topic()] = range_writer_->published();
    if (relay_writer_) j["published"][relay_writer_->topic()] = relay_writer_->published();
    j["published"][health_->topic()] = health_->published();
    std::ofstream(stats_file_) << j.dump(2) << "\n";
  }

  // parameters
  static constexpr std::size_t kEstimatorNameMax = 32;
  std::string role_, vehicle_, ns_, beacon_vehicle_, stats_file_;
  std::string relay_estimator_, relay_vehicle_;
  double relay_max_age_s_ = 60.0;
  bool vehicle_role_ = true, data_mode_ = true;
  int own_address_ = 1, peer_address_ = 2, beacon_id_ = 1;
  double period_s_ = 10.0, sound_speed_mps_ = 1500.0, reply_timeout_s_ = 5.0;
  double transducer_depth_m_ = 0.0, max_extrapolation_s_ = 2.0, max_packet_age_s_ = 60.0;
  double health_period_s_ = 1.0;
  Datum datum_;
  driver_io::LinkConfig link_cfg_;
  evologics::CommandFraming framing_;
  evologics::DecoderConfig dec_cfg_;
  evologics::RangingConfig ranging_cfg_;
  std::optional<beacon::Key> key_;

  // DDS
  std::unique_ptr<rt::Participant> participant_;
  std::unique_ptr<rt::HealthPublisher> health_;
  std::unique_ptr<rt::Writer<msg::AcousticRange, msg::AcousticRangePubSubType>> range_writer_;
  std::unique_ptr<rt::Reader<msg::GnssFix, msg::GnssFixPubSubType>> gnss_reader_;
  std::unique_ptr<rt::Writer<msg::NavEstimate, msg::NavEstimatePubSubType>> relay_writer_;
  std::unique_ptr<rt::Reader<msg::NavEstimate, msg::NavEstimatePubSubType>> nav_reader_;

  // I/O thread and everything it alone touches
  std::unique_ptr<asio::io_context> io_;
  std::optional<asio::executor_work_guard<asio::io_context::executor_type>> work_;
  std::thread thread_;
  std::unique_ptr<driver_io::DeviceLink> link_;
  std::unique_ptr<asio::system_timer> cycle_timer_, deadline_timer_;
  std::unique_ptr<asio::steady_timer> health_timer_;
  std::optional<LocalFrame> frame_;
  std::optional<evologics::Decoder> decoder_;
  std::optional<evologics::RangingCycle> ranging_;
  std::optional<beacon::Receiver> receiver_;
  std::optional<beacon::Sender> sender_;
  std::optional<PositionHistory> history_;
  std::optional<beacon::Packet> reply_;
  std::optional<msg::NavEstimate> relay_nav_;
  std::uint32_t current_ping_seq_ = 0;
  std::int64_t next_ping_ns_ = 0;
  std::uint64_t link_ups_ = 0;
  RoleCounters counters_;
  std::atomic<bool> stop_flag_{false};
  bool stopping_ = false;  // io thread only

  mutable std::mutex failure_mutex_;
  std::string failure_;
};

}  // namespace

std::unique_ptr<rt::Component> make_modem_component() { return std::make_unique<ModemComponent>(); }

}  // namespace sbnav::modem
