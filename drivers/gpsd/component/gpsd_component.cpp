#include "gpsd_component.hpp"

#include <gps.h>
#include <sbnav/msg/GnssFixPubSubTypes.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <thread>

#include "sbnav/drivers/gpsd/fix_conversion.hpp"
#include "sbnav/runtime/dds/dds.hpp"
#include "sbnav/runtime/dds/health.hpp"

namespace sbnav::drivers::gpsd {
namespace {

using Clock = std::chrono::steady_clock;

std::int64_t to_ns(const timespec_t& t) {
  return static_cast<std::int64_t>(t.tv_sec) * 1'000'000'000 + static_cast<std::int64_t>(t.tv_nsec);
}

bool is_class(const char* json, const char* cls) {
  const std::string prefix = std::string("{\"class\":\"") + cls + "\"";
  return std::strncmp(json, prefix.c_str(), prefix.size()) == 0;
}

std::string errno_text(const char* what) {
  const int e = errno;
  return std::string(what) + ": " + (e != 0 ? gps_errstr(e) : "connection closed");
}

class GnssComponent : public runtime::dds::Component {
 public:
  GnssComponent() : Component("gpsd") {}

 protected:
  void on_configure(runtime::dds::Params& p) override {
    host_ = p.string("host", "127.0.0.1", "gpsd host");
    port_ = p.integer("port", 2947, 1, 65535, "gpsd TCP port");
    vehicle_ = p.string("vehicle", "", "vehicle name (topic rt/sbnav/[ns/]<vehicle>/gnss)", true);
    ns_ = p.string("ns", "", "topic namespace");
    gpsd::ConverterConfig c;
    c.datum_lat_deg =
        p.number("datum_lat_deg", gpsd::kNaN, "deg", -90.0, 90.0,
                 "latitude of the local NED origin (required unless datum_from_first_fix)");
    c.datum_lon_deg = p.number("datum_lon_deg", gpsd::kNaN, "deg", -180.0, 180.0,
                               "longitude of the local NED origin");
    c.datum_alt_m = p.number("datum_alt_m", gpsd::kNaN, "m", -1e4, 1e5,
                             "height of the local NED origin above the WGS84 ellipsoid");
    c.datum_from_first_fix =
        p.boolean("datum_from_first_fix", false, "the first published fix is the local origin");
    c.uere_m = p.number("uere_m", gpsd::kNaN, "m", 0.0, 1e4,
                        "per-axis 1-sigma range error: sigma_h = hdop * uere_m when gpsd gives no "
                        "GST, epx/epy or eph");
    c.min_mode = static_cast<int>(
        p.integer("min_mode", 2, 2, 3, "lowest gpsd fix mode published (2: 2-D, 3: 3-D)"));
    c.gst_max_age_s = p.number("gst_max_age_s", 1.5, "s", 0.0, 60.0,
                               "a GST report farther than this from the fix time is not its sigma");
    reconnect_min_s_ = p.number("reconnect_min_s", 0.5, "s", 0.01, 60.0, "first reconnect delay");
    reconnect_max_s_ = p.number("reconnect_max_s", 8.0, "s", 0.01, 3600.0,
                                "longest reconnect delay (doubling from reconnect_min_s)");
    if (reconnect_max_s_ < reconnect_min_s_)
      throw runtime::dds::ParamError("reconnect_max_s must be >= reconnect_min_s");
    fix_timeout_s_ = p.number("fix_timeout_s", 5.0, "s", 0.1, 3600.0,
                              "Health is degraded when no fix came for this long");
    health_period_s_ = p.number("health_period_s", 1.0, "s", 0.01, 3600.0,
                                "Health publication period (wall clock)");
    fix_readers_ =
        static_cast<int>(p.integer("fix_readers", 0, 0, 64,
                                   "before connecting to gpsd, wait (up to match_timeout_s) until "
                                   "the gnss topic has this many readers"));
    match_timeout_ = std::chrono::milliseconds(
        static_cast<std::int64_t>(1000.0 * p.number("match_timeout_s", 10.0, "s", 0.0, 3600.0,
                                                    "how long to wait for fix_readers")));
    stats_file_ = p.string("stats_file", "", "where to write the counters at deactivation (JSON)");
    try {
      converter_ = std::make_unique<gpsd::FixConverter>(c);
    } catch (const std::invalid_argument& e) {
      throw runtime::dds::ParamError(p.source() + ": " + e.what());
    }
    const std::string id = (ns_.empty() ? "" : ns_ + "/") + vehicle_;
    participant_ =
        std::make_unique<runtime::dds::Participant>("gnss_" + (ns_.empty() ? "" : ns_ + "_") + vehicle_);
    writer_ = std::make_unique<runtime::dds::Writer<msg::GnssFix, msg::GnssFixPubSubType>>(
        *participant_, runtime::dds::topic_name(ns_, vehicle_, "gnss"));
    health_ = std::make_unique<runtime::dds::HealthPublisher>(*participant_, "gnss/" + id);
  }

  void on_activate() override {
    if (fix_readers_ > 0 && !writer_->wait_for_readers(fix_readers_, match_timeout_))
      throw runtime::dds::DdsError("fewer than " + std::to_string(fix_readers_) + " readers on " +
                         writer_->topic() + " within match_timeout_s");
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = false;
    }
    stop_flag_ = false;
    thread_ = std::thread([this] { run(); });
  }

  void on_deactivate() override {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    stop_flag_ = true;
    cv_.notify_all();
    if (thread_.joinable()) thread_.join();
    publish_health();
    const auto deadline = Clock::now() + std::chrono::seconds(3);
    auto left = [&] {
      return std::max(
          std::chrono::milliseconds(0),
          std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()));
    };
    writer_->wait_for_acknowledgments(left());
    health_->wait_for_acknowledgments(left());
    write_stats();
  }

  void on_release() override {
    health_.reset();
    writer_.reset();
    participant_.reset();
  }

  std::string failure() const override {
    std::lock_guard<std::mutex> lock(mutex_);
    return failure_;
  }

 private:
  struct Counters {
    std::uint64_t tpv = 0, sky = 0, gst = 0, other = 0;
    std::uint64_t connects = 0, reconnects = 0, disconnects = 0, connect_failures = 0;
    std::uint64_t gpsd_errors = 0;  // stream/read errors and gpsd ERROR reports
  };

  bool stopping() {
    std::lock_guard<std::mutex> lock(mutex_);
    return stop_;
  }

  // Sleeps `s` seconds or until deactivation; false when stopping.
  bool sleep_for(double s) {
    std::unique_lock<std::mutex> lock(mutex_);
    return !cv_.wait_for(lock, std::chrono::duration<double>(s), [&] { return stop_; });
  }

  void set_error(const std::string& e) {
    std::lock_guard<std::mutex> lock(mutex_);
    last_error_ = e;
  }

  void run() {
    auto data = std::make_unique<gps_data_t>();
    double backoff_s = reconnect_min_s_;
    next_health_ = Clock::now();
    while (!stopping()) {
      maybe_publish_health();
      *data = gps_data_t{};
      errno = 0;
      const std::string port = std::to_string(port_);
      if (gps_open(host_.c_str(), port.c_str(), data.get()) != 0) {
        {
          std::lock_guard<std::mutex> lock(mutex_);
          ++c_.connect_failures;
          last_error_ = errno_text(("cannot connect to gpsd at " + host_ + ":" + port).c_str());
        }
        if (!backoff(backoff_s)) break;
        continue;
      }
      bool got_data = false;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (c_.connects++ > 0) ++c_.reconnects;
        connected_ = true;
      }
      if (gps_stream(data.get(), WATCH_ENABLE | WATCH_JSON, nullptr) != 0) {
        std::lock_guard<std::mutex> lock(mutex_);
        ++c_.gpsd_errors;
        last_error_ = errno_text("gps_stream");
      } else {
        got_data = read_loop(*data);
      }
      gps_close(data.get());
      {
        std::lock_guard<std::mutex> lock(mutex_);
        connected_ = false;
      }
      if (stopping()) break;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        ++c_.disconnects;
      }
      if (got_data) backoff_s = reconnect_min_s_;  // a healthy session resets the back-off
      if (!backoff(backoff_s)) break;
    }
  }

  bool backoff(double& backoff_s) {
    const double wait_s = backoff_s;
    backoff_s = std::min(2.0 * backoff_s, reconnect_max_s_);
    // Health keeps flowing while disconnected.
    const auto until = Clock::now() + std::chrono::duration<double>(wait_s);
    while (Clock::now() < until) {
      maybe_publish_health();
      const double left_s = std::chrono::duration<double>(until - Clock::now()).count();
      if (!sleep_for(std::min(left_s, health_period_s_))) return false;
    }
    return !stopping();
  }

  // Returns whether any report arrived; ends on a read error, gpsd gone, or deactivation.
  bool read_loop(gps_data_t& data) {
    bool got = false;
    int empty_reads = 0;
    char buf[8192];  // a copy of the report: only its class is read from it
    while (!stopping()) {
      maybe_publish_health();
      errno = 0;
      if (!gps_waiting(&data, 200000)) {
        if (errno != 0) {
          std::lock_guard<std::mutex> lock(mutex_);
          ++c_.gpsd_errors;
          last_error_ = errno_text("gps_waiting");
          return got;
        }
        continue;
      }
      errno = 0;
      buf[0] = '\0';
      const int n = gps_read(&data, buf, static_cast<int>(sizeof buf));
      if (n < 0) {
        std::lock_guard<std::mutex> lock(mutex_);
        ++c_.gpsd_errors;
        last_error_ = errno_text("gpsd connection lost");
        return got;
      }
      if (n == 0) {
        // Readable but no complete report: gpsd closing or a partial line. Bounded, so EOF
        // reported this way never turns into a busy loop.
        if (++empty_reads > 100) {
          std::lock_guard<std::mutex> lock(mutex_);
          ++c_.gpsd_errors;
          last_error_ = "gpsd connection lost (no data on a readable socket)";
          return got;
        }
        continue;
      }
      empty_reads = 0;
      got = true;
      buf[sizeof buf - 1] = '\0';
      if (!handle(buf, data)) return got;
    }
    return got;
  }

  // False when the component must stop (a failed write).
  bool handle(const char* json, const gps_data_t& d) {
    if (is_class(json, "GST")) {
      std::lock_guard<std::mutex> lock(mutex_);
      ++c_.gst;
      gst_lat_m_ = d.gst.lat_err_deviation;
      gst_lon_m_ = d.gst.lon_err_deviation;
      gst_time_ns_ = to_ns(d.gst.utctime);
      return true;
    }
    if (is_class(json, "SKY")) {
      std::lock_guard<std::mutex> lock(mutex_);
      ++c_.sky;
      return true;
    }
    if (is_class(json, "ERROR")) {
      std::lock_guard<std::mutex> lock(mutex_);
      ++c_.gpsd_errors;
      last_error_ = std::string("gpsd: ") + d.error;
      return true;
    }
    if (!is_class(json, "TPV")) {
      std::lock_guard<std::mutex> lock(mutex_);
      ++c_.other;
      return true;
    }
    gpsd::TpvInput in;
    in.mode = d.fix.mode;
    in.status = d.fix.status;
    in.time_ns = to_ns(d.fix.time);
    in.lat_deg = d.fix.latitude;
    in.lon_deg = d.fix.longitude;
    in.alt_hae_m = d.fix.altHAE;
    in.eph_m = d.fix.eph;
    in.epx_m = d.fix.epx;
    in.epy_m = d.fix.epy;
    in.hdop = d.dop.hdop;
    gpsd::FixOutput out;
    std::string why;
    gpsd::FixConverter::Verdict v;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ++c_.tpv;
      in.gst_lat_m = gst_lat_m_;
      in.gst_lon_m = gst_lon_m_;
      in.gst_time_ns = gst_time_ns_;
      v = converter_->convert(in, out, &why);
      if (v == gpsd::FixConverter::Verdict::kRejected) last_error_ = "rejected TPV: " + why;
    }
    if (v != gpsd::FixConverter::Verdict::kFix) return true;
    msg::GnssFix m;
    m.stamp_ns(out.stamp_ns);
    m.lat_deg(out.lat_deg);
    m.lon_deg(out.lon_deg);
    m.alt_m(out.alt_m);
    m.x_m(out.x_m);
    m.y_m(out.y_m);
    m.fix_type(out.fix_type);
    m.hdop(out.hdop);
    m.sigma_h_m(out.sigma_h_m);
    try {
      writer_->write(m, &stop_flag_);
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!stop_) failure_ = e.what();
      return false;
    }
    std::lock_guard<std::mutex> lock(mutex_);
    last_fix_ = Clock::now();
    ++published_;
    return true;
  }

  void maybe_publish_health() {
    if (Clock::now() < next_health_) return;
    publish_health();
    next_health_ = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                      std::chrono::duration<double>(health_period_s_));
  }

  std::map<std::string, std::uint64_t> counters_locked() const {
    const auto& k = converter_->counters();
    return {{"fixes", published_},
            {"no_fix", k.no_fix},
            {"rejected", k.rejected()},
            {"rejected_non_finite", k.rejected_non_finite},
            {"rejected_range", k.rejected_range},
            {"rejected_no_time", k.rejected_no_time},
            {"tpv_reports", c_.tpv},
            {"sky_reports", c_.sky},
            {"gst_reports", c_.gst},
            {"other_reports", c_.other},
            {"connects", c_.connects},
            {"reconnects", c_.reconnects},
            {"disconnects", c_.disconnects},
            {"connect_failures", c_.connect_failures},
            {"gpsd_errors", c_.gpsd_errors}};
  }

  void publish_health() {
    runtime::dds::HealthState state = runtime::dds::HealthState::kNormal;
    std::map<std::string, std::uint64_t> c;
    std::string error;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      c = counters_locked();
      const double since_fix_s = std::chrono::duration<double>(Clock::now() - last_fix_).count();
      if (!connected_) {
        state = runtime::dds::HealthState::kDegraded;
        error = last_error_.empty() ? "not connected to gpsd" : last_error_;
      } else if (published_ == 0) {
        state = runtime::dds::HealthState::kBoot;
        error = last_error_;
      } else if (since_fix_s > fix_timeout_s_) {
        state = runtime::dds::HealthState::kDegraded;
        error = "no fix for " + std::to_string(static_cast<int>(since_fix_s)) + " s";
      }
    }
    try {
      health_->publish(state, c, error);
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!stop_) failure_ = std::string("health: ") + e.what();
    }
  }

  void write_stats() {
    if (stats_file_.empty()) return;
    nlohmann::json j;
    j["component"] = name();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      j["counters"] = counters_locked();
      j["last_error"] = last_error_;
    }
    j["published"][writer_->topic()] = writer_->published();
    j["published"][health_->topic()] = health_->published();
    std::ofstream f(stats_file_);
    f << j.dump(2) << "\n";
    if (!f) throw std::runtime_error("cannot write " + stats_file_);
  }

  std::string host_, vehicle_, ns_, stats_file_;
  std::int64_t port_ = 2947;
  double reconnect_min_s_ = 0.5, reconnect_max_s_ = 8.0, fix_timeout_s_ = 5.0,
         health_period_s_ = 1.0;
  int fix_readers_ = 0;
  std::chrono::milliseconds match_timeout_{10000};
  std::unique_ptr<runtime::dds::Participant> participant_;
  std::unique_ptr<runtime::dds::Writer<msg::GnssFix, msg::GnssFixPubSubType>> writer_;
  std::unique_ptr<runtime::dds::HealthPublisher> health_;

  mutable std::mutex mutex_;  // guards everything below
  std::condition_variable cv_;
  bool stop_ = false;
  std::atomic<bool> stop_flag_{false};
  std::unique_ptr<gpsd::FixConverter> converter_;
  Counters c_;
  std::uint64_t published_ = 0;
  bool connected_ = false;
  Clock::time_point last_fix_{};
  double gst_lat_m_ = gpsd::kNaN, gst_lon_m_ = gpsd::kNaN;
  std::int64_t gst_time_ns_ = 0;
  std::string last_error_, failure_;

  Clock::time_point next_health_{};  // publishing thread only
  std::thread thread_;
};

}  // namespace

std::unique_ptr<runtime::dds::Component> make_component() { return std::make_unique<GnssComponent>(); }

}  // namespace sbnav::drivers::gpsd
