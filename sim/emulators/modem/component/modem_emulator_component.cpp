#include "modem_emulator_component.hpp"

#include <sbnav/msg/GroundTruthPubSubTypes.h>

#include <chrono>
#include <condition_variable>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "sbnav/sim/emulators/modem/modem_emulator.hpp"
#include "sbnav/runtime/dds/dds.hpp"
#include "sbnav/runtime/dds/health.hpp"

namespace sbnav::sim::emulators::modem {
namespace {

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const auto b = item.find_first_not_of(' ');
    const auto e = item.find_last_not_of(' ');
    out.push_back(b == std::string::npos ? "" : item.substr(b, e - b + 1));
  }
  return out;
}

int to_int(const std::string& source, const std::string& key, const std::string& s, int lo,
           int hi) {
  std::size_t used = 0;
  int v = 0;
  try {
    v = std::stoi(s, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != s.size() || v < lo || v > hi)
    throw runtime::dds::ParamError(source + ": " + key + ": '" + s + "' is not an integer in " +
                         std::to_string(lo) + ".." + std::to_string(hi));
  return v;
}

class ModemEmulatorComponent : public runtime::dds::Component {
 public:
  ModemEmulatorComponent() : Component("modem_emulator") {}

 protected:
  void on_configure(runtime::dds::Params& p) override {
    ns_ = p.string("ns", "", "topic namespace");
    const auto addresses = split(p.string(
        "addresses", "", "acoustic addresses of the modems, comma-separated (e.g. 1,2)", true));
    const auto vehicles = split(p.string(
        "vehicles", "",
        "vehicle of each modem (GroundTruth rt/sbnav/[ns/]<v>/truth), comma-separated", true));
    const std::string ports_text =
        p.string("ports", "", "TCP port of each modem, comma-separated; empty or 0: ephemeral");
    auto ports =
        ports_text.empty() ? std::vector<std::string>(addresses.size(), "0") : split(ports_text);
    if (vehicles.size() != addresses.size() || ports.size() != addresses.size())
      throw runtime::dds::ParamError(p.source() +
                           ": addresses, vehicles and ports must have as many entries");
    std::vector<ModemSpec> specs;
    for (std::size_t i = 0; i < addresses.size(); ++i) {
      if (vehicles[i].empty()) throw runtime::dds::ParamError(p.source() + ": vehicles: empty name");
      specs.push_back({to_int(p.source(), "addresses", addresses[i], 1, 254), vehicles[i],
                       to_int(p.source(), "ports", ports[i], 0, 65535)});
    }
    ports_file_ =
        p.string("ports_file", "",
                 "file that receives one 'address port vehicle' line per modem once listening");
    ChannelConfig c;
    c.sound_speed_mps = p.number("sound_speed_mps", 1500.0, "m/s", 1300.0, 1700.0,
                                 "true sound speed of the channel");
    c.time_noise_s =
        p.number("time_noise_s", 0.0, "s", 0.0, 1.0, "1-sigma noise of the measured one-way time");
    c.loss_probability = p.number("loss_probability", 0.0, "1", 0.0, 1.0,
                                  "probability that a message is lost (FAILEDIM)");
    c.false_probability = p.number("false_probability", 0.0, "1", 0.0, 1.0,
                                   "probability of a false response (random time)");
    c.multipath_probability = p.number("multipath_probability", 0.0, "1", 0.0, 1.0,
                                       "probability of a multipath (longer) time");
    c.multipath_min_m =
        p.number("multipath_min_m", 5.0, "m", 0.0, 10000.0, "shortest multipath excess");
    c.multipath_max_m =
        p.number("multipath_max_m", 100.0, "m", 0.0, 10000.0, "longest multipath excess");
    c.max_range_m =
        p.number("max_range_m", 5000.0, "m", 1.0, 100000.0, "beyond it messages are lost");
    c.ack_timeout_s = p.number("ack_timeout_s", 3.0, "s", 0.0, 600.0,
                               "mission seconds from a lost message to FAILEDIM");
    c.im_duration_s = p.number("im_duration_s", 0.0, "s", 0.0, 10.0,
                               "duration of an instant message on the water");
    c.time_scale = p.number("time_scale", 1.0, "1", 0.01, 1000.0,
                            "mission seconds per wall second (delays are divided by it)");
    c.seed = static_cast<std::uint64_t>(
        p.integer("seed", 1, 0, INT64_MAX, "seed of the channel's random stream"));
    c.bind_address = p.string("bind_address", "127.0.0.1", "address the TCP servers listen on");
    if (c.multipath_max_m < c.multipath_min_m)
      throw runtime::dds::ParamError(p.source() + ": multipath_max_m < multipath_min_m");
    health_period_ = std::chrono::milliseconds(static_cast<std::int64_t>(
        1000.0 * p.number("health_period_s", 1.0, "s", 0.01, 3600.0, "Health publication period")));
    try {
      emulator_ = std::make_unique<ModemEmulator>(specs, c);
    } catch (const std::invalid_argument& e) {
      throw runtime::dds::ParamError(p.source() + ": " + e.what());
    }
    for (const auto& s : specs) vehicles_.push_back(s.vehicle);
    specs_ = specs;
    participant_ =
        std::make_unique<runtime::dds::Participant>("modem_emulator" + (ns_.empty() ? "" : "_" + ns_));
    health_ = std::make_unique<runtime::dds::HealthPublisher>(
        *participant_, "modem_emulator" + (ns_.empty() ? "" : "/" + ns_));
  }

  void on_activate() override {
    std::set<std::string> done;
    for (const auto& v : vehicles_) {
      if (!done.insert(v).second) continue;
      truth_.push_back(std::make_unique<runtime::dds::Reader<msg::GroundTruth, msg::GroundTruthPubSubType>>(
          *participant_, runtime::dds::topic_name(ns_, v, "truth"), [this, v](const msg::GroundTruth& t) {
            emulator_->set_position(v, t.x_m(), t.y_m(), t.depth_m());
          }));
    }
    emulator_->start();
    if (!ports_file_.empty()) {
      std::ofstream f(ports_file_ + ".tmp");
      for (std::size_t i = 0; i < specs_.size(); ++i)
        f << specs_[i].address << " " << emulator_->port(i) << " " << specs_[i].vehicle << "\n";
      f.close();
      std::rename((ports_file_ + ".tmp").c_str(), ports_file_.c_str());
    }
    stop_ = false;
    health_thread_ = std::thread([this] {
      std::unique_lock<std::mutex> lock(mutex_);
      while (!stop_) {
        lock.unlock();
        publish_health();
        lock.lock();
        cv_.wait_for(lock, health_period_, [this] { return stop_; });
      }
    });
  }

  void on_deactivate() override {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
      cv_.notify_all();
    }
    if (health_thread_.joinable()) health_thread_.join();
    truth_.clear();
    emulator_->stop();
    publish_health();
  }

  void on_release() override {
    truth_.clear();
    emulator_.reset();
    health_.reset();
    participant_.reset();
  }

 private:
  void publish_health() {
    const ModemEmulatorCounters k = emulator_->counters();
    std::map<std::string, std::uint64_t> c{{"connections", k.connections},
                                           {"commands", k.commands},
                                           {"bad_commands", k.bad_commands},
                                           {"sent", k.sent},
                                           {"delivered", k.delivered},
                                           {"undelivered", k.undelivered},
                                           {"lost", k.lost},
                                           {"out_of_range", k.out_of_range},
                                           {"unknown_position", k.unknown_position},
                                           {"false_responses", k.false_responses},
                                           {"multipath", k.multipath},
                                           {"injected_bytes", k.injected_bytes}};
    try {
      health_->publish(k.bad_commands > 0 ? runtime::dds::HealthState::kDegraded : runtime::dds::HealthState::kNormal,
                       c, k.bad_commands > 0 ? "host sent bad commands" : "");
    } catch (const std::exception&) {
    }
  }

  std::string ns_, ports_file_;
  std::vector<std::string> vehicles_;
  std::vector<ModemSpec> specs_;
  std::chrono::milliseconds health_period_{1000};
  std::unique_ptr<ModemEmulator> emulator_;
  std::unique_ptr<runtime::dds::Participant> participant_;
  std::unique_ptr<runtime::dds::HealthPublisher> health_;
  std::vector<std::unique_ptr<runtime::dds::Reader<msg::GroundTruth, msg::GroundTruthPubSubType>>> truth_;
  std::mutex mutex_;
  std::condition_variable cv_;
  bool stop_ = false;
  std::thread health_thread_;
};

}  // namespace

std::unique_ptr<runtime::dds::Component> make_modem_emulator_component() {
  return std::make_unique<ModemEmulatorComponent>();
}

}  // namespace sbnav::sim::emulators::modem
