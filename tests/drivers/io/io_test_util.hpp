#pragma once
// Helpers of the driver I/O tests: a private DDS domain, samples collected from Fast DDS's
// threads, the latest Health per component, a synthetic truth publisher, a component guard.

#include <gtest/gtest.h>
#include <sbnav/msg/AcousticRangePubSubTypes.h>
#include <sbnav/msg/GnssFixPubSubTypes.h>
#include <sbnav/msg/GroundTruthPubSubTypes.h>
#include <sbnav/msg/HealthPubSubTypes.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "sbnav/runtime/dds/component.hpp"
#include "sbnav/runtime/dds/dds.hpp"
#include "sbnav/runtime/dds/health.hpp"

#include "support/inbox.hpp"

namespace sbnav::iotest {

using namespace std::chrono_literals;

inline std::int64_t utc_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

/// A domain of this process's own, and a namespace per test.
inline std::string private_namespace() {
  const int pid = static_cast<int>(::getpid());
  ::setenv("SBNAV_DOMAIN", std::to_string(20 + (pid + 7) % 190).c_str(), 1);
  static int index = 0;
  return "io" + std::to_string(pid) + "n" + std::to_string(index++);
}

using test::Inbox;

/// The latest Health of every component.
class HealthWatch {
 public:
  explicit HealthWatch(runtime::dds::Participant& p)
      : reader_(p, "rt/sbnav/health", [this](const msg::Health& h) {
          std::lock_guard<std::mutex> lock(m_);
          latest_[h.component_name().to_string()] = h;
          cv_.notify_all();
        }) {}

  std::optional<std::uint64_t> counter(const std::string& component, const std::string& name) {
    std::lock_guard<std::mutex> lock(m_);
    return counter_locked(component, name);
  }
  std::optional<int> state(const std::string& component) {
    std::lock_guard<std::mutex> lock(m_);
    auto it = latest_.find(component);
    if (it == latest_.end()) return std::nullopt;
    return it->second.state();
  }
  std::string last_error(const std::string& component) {
    std::lock_guard<std::mutex> lock(m_);
    auto it = latest_.find(component);
    return it == latest_.end() ? "" : it->second.last_error().to_string();
  }
  /// Waits until pred(latest Health of `component`) holds.
  bool wait(const std::string& component, std::function<bool(const msg::Health&)> pred,
            std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(m_);
    return cv_.wait_for(lock, timeout, [&] {
      auto it = latest_.find(component);
      return it != latest_.end() && pred(it->second);
    });
  }
  bool wait_counter(const std::string& component, const std::string& name, std::uint64_t at_least,
                    std::chrono::milliseconds timeout) {
    return wait(
        component,
        [&](const msg::Health& h) {
          for (const auto& c : h.counters())
            if (c.name().to_string() == name) return c.value() >= at_least;
          return false;
        },
        timeout);
  }

 private:
  std::optional<std::uint64_t> counter_locked(const std::string& component,
                                              const std::string& name) {
    auto it = latest_.find(component);
    if (it == latest_.end()) return std::nullopt;
    for (const auto& c : it->second.counters())
      if (c.name().to_string() == name) return c.value();
    return std::nullopt;
  }
  std::mutex m_;
  std::condition_variable cv_;
  std::map<std::string, msg::Health> latest_;
  runtime::dds::Reader<msg::Health, msg::HealthPubSubType> reader_;
};

/// A vehicle's true state as a function of UTC time.
struct TrueState {
  double x_m = 0.0, y_m = 0.0, depth_m = 0.0, heading_rad = 0.0, speed_mps = 0.0;
};
using Trajectory = std::function<TrueState(std::int64_t utc_ns)>;

/// Publishes GroundTruth (and, for `gnss_vehicle`, GnssFix without a datum: local x, y only,
/// like the simulator) at 10 Hz, stamped with the UTC clock.
class TruthPublisher {
 public:
  TruthPublisher(runtime::dds::Participant& p, const std::string& ns,
                 std::map<std::string, Trajectory> vehicles, const std::string& gnss_vehicle = "")
      : vehicles_(std::move(vehicles)) {
    for (const auto& [name, f] : vehicles_)
      truth_[name] = std::make_unique<runtime::dds::Writer<msg::GroundTruth, msg::GroundTruthPubSubType>>(
          p, runtime::dds::topic_name(ns, name, "truth"));
    if (!gnss_vehicle.empty()) {
      gnss_name_ = gnss_vehicle;
      gnss_ = std::make_unique<runtime::dds::Writer<msg::GnssFix, msg::GnssFixPubSubType>>(
          p, runtime::dds::topic_name(ns, gnss_vehicle, "gnss"));
    }
    thread_ = std::thread([this] {
      while (!stop_) {
        const std::int64_t t = utc_now_ns();
        for (const auto& [name, f] : vehicles_) {
          const TrueState s = f(t);
          msg::GroundTruth g;
          g.stamp_ns(t);
          g.x_m(s.x_m);
          g.y_m(s.y_m);
          g.depth_m(s.depth_m);
          g.heading_rad(s.heading_rad);
          g.speed_mps(s.speed_mps);
          truth_[name]->write(g, &stop_);
          if (gnss_ && name == gnss_name_) {
            msg::GnssFix fix;
            fix.stamp_ns(t);
            fix.lat_deg(std::nan(""));
            fix.lon_deg(std::nan(""));
            fix.alt_m(0.0);
            fix.x_m(s.x_m);
            fix.y_m(s.y_m);
            fix.fix_type(3);
            fix.hdop(0.8);
            fix.sigma_h_m(0.02);
            gnss_->write(fix, &stop_);
          }
        }
        std::this_thread::sleep_for(100ms);
      }
    });
  }
  ~TruthPublisher() {
    stop_ = true;
    thread_.join();
  }

 private:
  std::map<std::string, Trajectory> vehicles_;
  std::map<std::string, std::unique_ptr<runtime::dds::Writer<msg::GroundTruth, msg::GroundTruthPubSubType>>>
      truth_;
  std::string gnss_name_;
  std::unique_ptr<runtime::dds::Writer<msg::GnssFix, msg::GnssFixPubSubType>> gnss_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

/// Configures and activates a component; deactivates and releases it when destroyed.
class Running {
 public:
  Running(std::unique_ptr<runtime::dds::Component> c, const std::string& yaml) : c_(std::move(c)) {
    runtime::dds::Params p = runtime::dds::Params::from_text(yaml, c_->name() + " test params");
    c_->configure(p);
    c_->activate();
  }
  ~Running() { stop(); }
  void stop() {
    if (!c_) return;
    if (c_->state() == runtime::dds::State::kActive) c_->deactivate();
    c_->release();
    c_.reset();
  }
  runtime::dds::Component& operator*() { return *c_; }

 private:
  std::unique_ptr<runtime::dds::Component> c_;
};

/// Waits until `inbox` holds `n` ranges of `status` (0 measured, 1 failed cycle), or for
/// `timeout`; returns the ranges of that status it holds.
inline std::vector<msg::AcousticRange> wait_ranges(Inbox<msg::AcousticRange>& inbox, int status,
                                                   std::size_t n, std::chrono::milliseconds timeout) {
  inbox.wait(
      [&](const std::vector<msg::AcousticRange>& v) {
        std::size_t k = 0;
        for (const auto& r : v) k += r.status() == status;
        return k >= n;
      },
      timeout);
  std::vector<msg::AcousticRange> out;
  for (const auto& r : inbox.all())
    if (r.status() == status) out.push_back(r);
  return out;
}

/// The ParamError message `c` gives when configured with `yaml`; "" when it configures (it is
/// then released).
inline std::string configure_error(std::unique_ptr<runtime::dds::Component> c, const std::string& yaml) {
  runtime::dds::Params p = runtime::dds::Params::from_text(yaml, "t");
  try {
    c->configure(p);
  } catch (const runtime::dds::ParamError& e) {
    return e.what();
  }
  c->release();
  return "";
}

}  // namespace sbnav::iotest
