#include "pd6_component.hpp"

#include <sbnav/msg/AttitudePubSubTypes.h>
#include <sbnav/msg/DepthPubSubTypes.h>
#include <sbnav/msg/DvlVelocityPubSubTypes.h>

#include <atomic>
#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>

#include "sbnav/drivers/io/device_link.hpp"
#include "sbnav/drivers/pd6/pd6.hpp"
#include "sbnav/runtime/dds/dds.hpp"
#include "sbnav/runtime/dds/health.hpp"

namespace sbnav::drivers::pd6 {
namespace {

namespace asio = boost::asio;

std::int64_t utc_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

struct EnsembleCounters {
  std::uint64_t ensembles = 0;
  std::uint64_t published = 0;
  std::uint64_t incomplete = 0;        ///< cut short by the next :SA (used if it has what we need)
  std::uint64_t missing_attitude = 0;  ///< not published: no :SA
  std::uint64_t missing_timing = 0;    ///< not published: no :TS (depth)
  std::uint64_t missing_velocity = 0;  ///< not published: no :BS
  std::uint64_t no_bottom_lock = 0;    ///< published with valid false
  std::uint64_t bad_device_time = 0;   ///< stamp_source device: :TS too far from the clock
  std::uint64_t not_newer = 0;         ///< stamp not after the previous one: dropped

  template <typename F>
  void for_each(F&& f) const {
    f("ensembles", ensembles);
    f("published", published);
    f("incomplete", incomplete);
    f("missing_attitude", missing_attitude);
    f("missing_timing", missing_timing);
    f("missing_velocity", missing_velocity);
    f("no_bottom_lock", no_bottom_lock);
    f("bad_device_time", bad_device_time);
    f("not_newer", not_newer);
  }
};

class DvlComponent : public runtime::dds::Component {
 public:
  DvlComponent() : Component("pd6") {}

 protected:
  void on_configure(runtime::dds::Params& p) override {
    link_cfg_.host = p.string("host", "127.0.0.1", "DVL TCP host (ignored with device)");
    link_cfg_.port = static_cast<int>(p.integer("port", 9002, 1, 65535, "DVL TCP port"));
    link_cfg_.device = p.string("device", "", "serial device instead of TCP (e.g. /dev/ttyUSB1)");
    link_cfg_.baud =
        static_cast<unsigned>(p.integer("baud", 9600, 1200, 4'000'000, "serial baud rate"));
    link_cfg_.backoff_initial_s =
        p.number("backoff_initial_s", 0.5, "s", 0.01, 600.0, "first reconnect delay");
    link_cfg_.backoff_max_s =
        p.number("backoff_max_s", 10.0, "s", 0.01, 3600.0, "longest reconnect delay (doubling)");
    link_cfg_.connect_timeout_s =
        p.number("connect_timeout_s", 5.0, "s", 0.01, 600.0, "TCP connect timeout");
    if (link_cfg_.backoff_max_s < link_cfg_.backoff_initial_s)
      throw runtime::dds::ParamError(p.source() + ": backoff_max_s < backoff_initial_s");
    vehicle_ = p.string("vehicle", "", "own vehicle name (topic prefix)", true);
    ns_ = p.string("ns", "", "topic namespace");
    const std::string src =
        p.string("stamp_source", "receive",
                 "receive: the host's UTC clock when the ensemble's last line arrived; "
                 "device: the :TS time (DVL clock, 10 ms steps)");
    if (src != "receive" && src != "device")
      throw runtime::dds::ParamError(p.source() + ": stamp_source must be receive or device, not '" + src +
                           "'");
    device_stamps_ = src == "device";
    max_clock_offset_ns_ =
        static_cast<std::int64_t>(1e9 * p.number("max_clock_offset_s", 0.0, "s", 0.0, 1e6,
                                                 "stamp_source device: drop ensembles whose :TS is "
                                                 "further from the host clock; 0: no check"));
    stats_file_ = p.string("stats_file", "", "where to write counters at deactivation (JSON)");
    health_period_s_ =
        p.number("health_period_s", 1.0, "s", 0.01, 3600.0, "Health publication period");
    const std::string who = (ns_.empty() ? "" : ns_ + "/") + vehicle_;
    participant_ =
        std::make_unique<runtime::dds::Participant>("dvl_" + (ns_.empty() ? "" : ns_ + "_") + vehicle_);
    health_ = std::make_unique<runtime::dds::HealthPublisher>(*participant_, "dvl/" + who);
    dvl_ = std::make_unique<runtime::dds::Writer<msg::DvlVelocity, msg::DvlVelocityPubSubType>>(
        *participant_, runtime::dds::topic_name(ns_, vehicle_, "dvl"));
    attitude_ = std::make_unique<runtime::dds::Writer<msg::Attitude, msg::AttitudePubSubType>>(
        *participant_, runtime::dds::topic_name(ns_, vehicle_, "attitude"));
    depth_ = std::make_unique<runtime::dds::Writer<msg::Depth, msg::DepthPubSubType>>(
        *participant_, runtime::dds::topic_name(ns_, vehicle_, "depth"));
  }

  void on_activate() override {
    stop_flag_ = false;
    stopping_ = false;
    io_ = std::make_unique<asio::io_context>();
    work_.emplace(io_->get_executor());
    decoder_.emplace();
    builder_.emplace();
    health_timer_ = std::make_unique<asio::steady_timer>(*io_);
    link_ = std::make_unique<io::DeviceLink>(
        *io_, link_cfg_, [this](std::string_view b) { on_bytes(b); },
        [this](bool) {
          decoder_->reset();  // a line cut by the disconnection is not continued
          builder_.emplace();
        });
    asio::post(*io_, [this] {
      link_->start();
      health_tick();
    });
    thread_ = std::thread([this] {
      try {
        io_->run();
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(failure_mutex_);
        failure_ = std::string("dvl: ") + e.what();
      }
    });
  }

  void on_deactivate() override {
    stop_flag_ = true;
    if (io_) {
      asio::post(*io_, [this] {
        stopping_ = true;  // a health tick that completed before the cancel must not re-arm
        link_->stop();
        health_timer_->cancel();
        publish_health();
        work_.reset();
      });
      if (thread_.joinable()) thread_.join();
    }
    // The last Health must reach the recorder, which the launcher stops after this process.
    if (health_) health_->wait_for_acknowledgments(std::chrono::seconds(2));
    write_stats();
    link_.reset();
    health_timer_.reset();
    io_.reset();
  }

  void on_release() override {
    dvl_.reset();
    attitude_.reset();
    depth_.reset();
    health_.reset();
    participant_.reset();
  }

  std::string failure() const override {
    std::lock_guard<std::mutex> lock(failure_mutex_);
    return failure_;
  }

 private:
  void on_bytes(std::string_view bytes) {
    decoder_->feed(bytes, [this](const pd6::Sentence& s) {
      if (auto e = builder_->add(s)) on_ensemble(*e);
    });
  }

  void on_ensemble(const pd6::Ensemble& e) {
    ++counters_.ensembles;
    if (!e.complete) ++counters_.incomplete;
    if (!e.attitude) {
      ++counters_.missing_attitude;
      return;
    }
    if (!e.timing) {
      ++counters_.missing_timing;
      return;
    }
    if (!e.bottom_ship) {
      ++counters_.missing_velocity;
      return;
    }
    const std::int64_t now_ns = utc_now_ns();
    std::int64_t stamp_ns = now_ns;
    if (device_stamps_) {
      stamp_ns = e.timing->time_ns;
      if (max_clock_offset_ns_ > 0 && std::llabs(stamp_ns - now_ns) > max_clock_offset_ns_) {
        ++counters_.bad_device_time;
        return;
      }
    }
    if (stamp_ns <= last_stamp_ns_) {
      ++counters_.not_newer;
      return;
    }
    last_stamp_ns_ = stamp_ns;
    const pd6::BodyVelocity v = pd6::body_velocity(*e.bottom_ship);
    msg::DvlVelocity d;
    d.stamp_ns(stamp_ns);
    // Without bottom lock the speeds are 0 and valid false (the estimator holds its last
    // valid speed); NaN would make it drop the whole DR sample.
    d.vx_mps(v.valid ? v.vx_mps : 0.0);
    d.vy_mps(v.valid ? v.vy_mps : 0.0);
    d.vz_mps(v.valid ? v.vz_mps : 0.0);
    d.valid(v.valid);
    if (!v.valid) ++counters_.no_bottom_lock;
    const double range_m = e.bottom_distance ? e.bottom_distance->range_m : std::nan("");
    d.bottom_range_m(std::isfinite(range_m) ? range_m : -1.0);
    msg::Attitude a;
    a.stamp_ns(stamp_ns);
    a.heading_rad(e.attitude->heading_rad);
    a.pitch_rad(e.attitude->pitch_rad);
    a.roll_rad(e.attitude->roll_rad);
    msg::Depth z;
    z.stamp_ns(stamp_ns);
    z.depth_m(e.timing->depth_m);
    try {
      dvl_->write(d, &stop_flag_);
      attitude_->write(a, &stop_flag_);
      depth_->write(z, &stop_flag_);
      ++counters_.published;
    } catch (const std::exception& ex) {
      std::lock_guard<std::mutex> lock(failure_mutex_);
      if (!stop_flag_) failure_ = std::string("dvl: ") + ex.what();
    }
  }

  std::map<std::string, std::uint64_t> all_counters() const {
    std::map<std::string, std::uint64_t> c;
    decoder_->counters().for_each(
        [&](const char* n, std::uint64_t v) { c[std::string("pd6.") + n] = v; });
    link_->counters().for_each(
        [&](const char* n, std::uint64_t v) { c[std::string("link.") + n] = v; });
    counters_.for_each([&](const char* n, std::uint64_t v) { c[n] = v; });
    c["link.connected"] = link_->connected() ? 1 : 0;
    c["link.backoff_ms"] = static_cast<std::uint64_t>(link_->backoff_s() * 1000.0);
    return c;
  }

  void health_tick() {
    publish_health();
    health_timer_->expires_after(
        std::chrono::nanoseconds(static_cast<std::int64_t>(health_period_s_ * 1e9)));
    health_timer_->async_wait([this](const boost::system::error_code& ec) {
      if (!ec && !stopping_) health_tick();
    });
  }

  void publish_health() {
    const auto& k = decoder_->counters();
    const std::uint64_t rejected = k.garbage + k.run_together + k.line_too_long + k.bad_bytes +
                                   k.unknown_sentence + k.bad_field_count + k.bad_number +
                                   k.bad_status + k.out_of_range + counters_.missing_attitude +
                                   counters_.missing_timing + counters_.missing_velocity +
                                   counters_.bad_device_time + counters_.not_newer;
    runtime::dds::HealthState state = runtime::dds::HealthState::kNormal;
    std::string why;
    if (!link_->connected()) {
      state = link_->counters().connects == 0 && link_->last_error().empty()
                  ? runtime::dds::HealthState::kBoot
                  : runtime::dds::HealthState::kError;
      why = "DVL " + link_->endpoint() + " not connected" +
            (link_->last_error().empty() ? "" : ": " + link_->last_error()) + "; retry in " +
            std::to_string(link_->backoff_s()) + " s";
    } else if (rejected > 0) {
      state = runtime::dds::HealthState::kDegraded;
      why = "rejected input, see counters";
    }
    try {
      health_->publish(state, all_counters(), why);
    } catch (const std::exception&) {
    }
  }

  void write_stats() {
    if (stats_file_.empty() || !decoder_) return;
    nlohmann::json j;
    j["component"] = name();
    j["counters"] = all_counters();
    j["published"][dvl_->topic()] = dvl_->published();
    j["published"][attitude_->topic()] = attitude_->published();
    j["published"][depth_->topic()] = depth_->published();
    // Health too, as every component counts it: what the bag must hold of it (HIL test).
    j["published"][health_->topic()] = health_->published();
    std::ofstream(stats_file_) << j.dump(2) << "\n";
  }

  std::string vehicle_, ns_, stats_file_;
  bool device_stamps_ = false;
  std::int64_t max_clock_offset_ns_ = 0;
  double health_period_s_ = 1.0;
  io::LinkConfig link_cfg_;

  std::unique_ptr<runtime::dds::Participant> participant_;
  std::unique_ptr<runtime::dds::HealthPublisher> health_;
  std::unique_ptr<runtime::dds::Writer<msg::DvlVelocity, msg::DvlVelocityPubSubType>> dvl_;
  std::unique_ptr<runtime::dds::Writer<msg::Attitude, msg::AttitudePubSubType>> attitude_;
  std::unique_ptr<runtime::dds::Writer<msg::Depth, msg::DepthPubSubType>> depth_;

  std::unique_ptr<asio::io_context> io_;
  std::optional<asio::executor_work_guard<asio::io_context::executor_type>> work_;
  std::thread thread_;
  std::unique_ptr<io::DeviceLink> link_;
  std::unique_ptr<asio::steady_timer> health_timer_;
  std::optional<pd6::Decoder> decoder_;
  std::optional<pd6::EnsembleBuilder> builder_;
  std::int64_t last_stamp_ns_ = 0;
  EnsembleCounters counters_;
  std::atomic<bool> stop_flag_{false};
  bool stopping_ = false;  // io thread only
  mutable std::mutex failure_mutex_;
  std::string failure_;
};

}  // namespace

std::unique_ptr<runtime::dds::Component> make_component() { return std::make_unique<DvlComponent>(); }

}  // namespace sbnav::drivers::pd6
