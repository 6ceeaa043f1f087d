/// @file
/// The modem driver's beacon role: answers pings with its GNSS position and publishes the
/// estimates the pings relay.

#include <sbnav/msg/GnssFixPubSubTypes.h>
#include <sbnav/msg/NavEstimatePubSubTypes.h>

#include <boost/asio/post.hpp>
#include <cmath>
#include <optional>

#include "modem_role.hpp"
#include "sbnav/drivers/evologics/position_history.hpp"

namespace sbnav::drivers::evologics {
namespace {

namespace asio = boost::asio;

class BeaconRole final : public ModemRole {
 public:
  BeaconRole(const ModemConfig& cfg, runtime::dds::Participant& participant, ReportFailure report)
      : ModemRole(cfg, participant, std::move(report)) {
    if (!cfg.relay_vehicle.empty())
      relay_writer_ = std::make_unique<runtime::dds::Writer<msg::NavEstimate, msg::NavEstimatePubSubType>>(
          participant, runtime::dds::topic_name(cfg.ns, cfg.relay_vehicle, "nav_relay"));
  }

  void drop_readers() override { gnss_reader_.reset(); }
  void release() override {
    gnss_reader_.reset();
    relay_writer_.reset();
  }
  void add_published(nlohmann::json& published) const override {
    if (relay_writer_) published[relay_writer_->topic()] = relay_writer_->published();
  }

 protected:
  void on_activate() override {
    history_.emplace(256, to_ns(cfg_.max_extrapolation_s));
    gnss_reader_ = std::make_unique<runtime::dds::Reader<msg::GnssFix, msg::GnssFixPubSubType>>(
        participant_, runtime::dds::topic_name(cfg_.ns, cfg_.beacon_vehicle, "gnss"),
        [this](const msg::GnssFix& f) { asio::post(*io_, [this, f] { on_gnss(f); }); });
  }

  void on_event(const evologics::Event& ev) override { beacon_event(ev); }

 private:
  void on_gnss(const msg::GnssFix& f) {
    Fix fix;
    fix.stamp_ns = f.stamp_ns();
    if (std::isfinite(f.lat_deg()) && std::isfinite(f.lon_deg())) {
      const Eigen::Vector2d xy = frame_->to_local_2d(f.lat_deg(), f.lon_deg());
      fix.x_m = xy.x();
      fix.y_m = xy.y();
    } else {
      fix.x_m = f.x_m();  // simulated fixes have no geodetic datum: local NED only
      fix.y_m = f.y_m();
    }
    fix.z_m = cfg_.transducer_depth_m;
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
    if (ev.im.source != cfg_.peer_address) {
      ++counters_.foreign_messages;
      return;
    }
    beacon_packet::Packet ping;
    if (receiver_->accept(ev.im.data, now_ns, ping) != beacon_packet::Verdict::kAccepted) return;
    if (ping.type != beacon_packet::MessageType::kPing) {
      ++counters_.replies_wrong_type;
      return;
    }
    // The message is reported once received whole: its first sound arrived `duration` earlier.
    const std::int64_t arrival_ns = now_ns - ev.im.duration_us * 1000;
    beacon_packet::Packet reply;
    reply.type = beacon_packet::MessageType::kReply;
    reply.time_ns = arrival_ns;
    reply.ping_sequence = ping.sequence;
    if (const auto pos = history_->at(arrival_ns)) {
      reply.flags = beacon_packet::flags::kPositionValid;
      if (pos->extrapolated) reply.flags |= beacon_packet::flags::kExtrapolated;
      if (pos->fix.differential) reply.flags |= beacon_packet::flags::kDifferential;
      const Geodetic g = frame_->to_geodetic_2d({pos->fix.x_m, pos->fix.y_m});
      reply.lat_deg = g.lat_deg;
      reply.lon_deg = g.lon_deg;
      reply.depth_m = pos->fix.z_m;
      reply.accuracy_m = std::isfinite(pos->fix.sigma_h_m) ? pos->fix.sigma_h_m : kNaN;
    } else {
      ++counters_.replies_no_position;  // answered anyway: the vehicle ends its cycle now
    }
    const beacon_packet::Encoded enc = sender_->send(reply);
    write(evologics::encode_send_im(cfg_.peer_address, enc.view(), false, cfg_.framing), "AT*SENDIM");
    ++counters_.pings_answered;
    // After the reply: the vehicle's cycle waits for it, the surface does not.
    if (ping.estimate) {
      ++counters_.estimates_received;
      publish_relay(*ping.estimate);
    }
  }

  /// The relayed estimate as NavEstimate in the local frame; the packet has no estimator name
  /// and no filter counters, so estimator is "relay" and the counters 0.
  void publish_relay(const beacon_packet::Estimate& e) {
    if (!relay_writer_) return;  // relay_vehicle empty: counted only
    msg::NavEstimate m;
    m.stamp_ns(e.stamp_ns);
    m.estimator("relay");
    const Eigen::Vector2d xy = frame_->to_local_2d(e.lat_deg, e.lon_deg);
    m.x_m(xy.x());
    m.y_m(xy.y());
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

  std::unique_ptr<runtime::dds::Reader<msg::GnssFix, msg::GnssFixPubSubType>> gnss_reader_;
  std::unique_ptr<runtime::dds::Writer<msg::NavEstimate, msg::NavEstimatePubSubType>> relay_writer_;
  std::optional<PositionHistory> history_;
};

}  // namespace

std::unique_ptr<ModemRole> make_beacon_role(const ModemConfig& cfg, runtime::dds::Participant& participant,
                                            ModemRole::ReportFailure report) {
  return std::make_unique<BeaconRole>(cfg, participant, std::move(report));
}

}  // namespace sbnav::drivers::evologics
