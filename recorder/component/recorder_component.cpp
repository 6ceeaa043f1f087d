#include "recorder_component.hpp"

#include <atomic>
#include <chrono>
#include <ctime>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include <yaml-cpp/yaml.h>

#include <map>

#include <spdlog/spdlog.h>

#include "sbnav/common/version.hpp"
#include "sbnav/recorder/mcap/mcap.hpp"
#include "sbnav/recorder/dds/recorder.hpp"
#include "sbnav/runtime/dds/dds.hpp"
#include "sbnav/runtime/dds/health.hpp"

namespace sbnav::recorder {
namespace fs = std::filesystem;

std::string next_free_path(const std::string& path) {
  const fs::path p(path);
  if (!fs::exists(p)) return path;
  for (int k = 1; k < 10000; ++k) {
    fs::path q = p.parent_path() / (p.stem().string() + "." + std::to_string(k) + p.extension().string());
    if (!fs::exists(q)) return q.string();
  }
  throw std::runtime_error("no free file name next to " + path);
}

std::string expand_date(const std::string& pattern, std::int64_t unix_s) {
  static const std::string kKey = "{date}";
  if (pattern.find(kKey) == std::string::npos) return pattern;
  const std::time_t t = static_cast<std::time_t>(unix_s);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char date[16];
  std::strftime(date, sizeof date, "%Y-%m-%d", &tm);
  std::string out = pattern;
  for (std::size_t at = out.find(kKey); at != std::string::npos; at = out.find(kKey, at + 10))
    out.replace(at, kKey.size(), date);
  return out;
}

namespace {

/// The files a mission names by a path relative to it (acoustic.sound_speed_profile, and an
/// estimator entry's range_model.sound_speed_profile), with their text. A file that cannot be
/// read is left out: the mission loader reports it.
std::map<std::string, std::string> referenced_files(const std::string& mission_path,
                                                    const std::string& mission_text) {
  std::map<std::string, std::string> out;
  auto add = [&](const YAML::Node& p) {
    if (!p || !p.IsScalar() || p.Scalar() == "ctd") return;
    const fs::path rel = p.Scalar();
    if (rel.is_absolute()) return;
    std::ifstream in(fs::path(mission_path).parent_path() / rel);
    if (!in) return;
    std::ostringstream s;
    s << in.rdbuf();
    out[rel.string()] = s.str();
  };
  try {
    const YAML::Node root = YAML::Load(mission_text);
    if (root["acoustic"]) add(root["acoustic"]["sound_speed_profile"]);
    if (root["estimators"] && root["estimators"].IsSequence())
      for (const auto& e : root["estimators"])
        if (e.IsMap() && e["range_model"] && e["range_model"].IsMap()) add(e["range_model"]["sound_speed_profile"]);
  } catch (const YAML::Exception&) {
  }
  return out;
}

std::vector<std::string> split_topics(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  for (std::string t; in >> t;) out.push_back(t);
  return out;
}

class RecorderComponent : public runtime::dds::Component {
 public:
  RecorderComponent() : Component("recorder") {}

  std::string failure() const override {
    if (recorder_) {
      const std::string f = recorder_->failure();
      if (!f.empty()) return "recording stopped: " + f;
    }
    std::lock_guard<std::mutex> lock(mutex_);
    return failure_;
  }

 protected:
  void on_configure(runtime::dds::Params& p) override {
    output_ = p.string("output", "",
                       "bag file to write (MCAP); if it exists, <stem>.1.mcap, ...; {date} is the UTC date at start",
                       true);
    topics_ = split_topics(p.string("topics", "", "topics to record, separated by spaces (empty: every topic)"));
    exclude_ = p.string("exclude", "", "ECMAScript regex of topics not to record");
    options_.compression = recorder::mcap::parse_compression(p.string("compression", "zstd", "zstd, lz4 or none"));
    options_.chunk_size_bytes = static_cast<uint64_t>(
        p.integer("chunk_size_bytes", 1 << 20, 4096, 1ll << 30, "a chunk closes at this many uncompressed bytes"));
    options_.chunk_duration_ns = static_cast<uint64_t>(
        1e9 * p.number("chunk_duration_s", 1.0, "s", 0.001, 3600.0, "...or after this much receive (wall) time"));
    chunk_mission_ns_ = static_cast<std::int64_t>(
        1e9 * p.number("chunk_mission_s", 1.0, "s", 0.0, 3600.0, "...or after this much mission time (0: off)"));
    options_.fsync_chunks = p.boolean("fsync", false, "fsync after every chunk (power-loss safety, slower)");
    stats_file_ = p.string("stats_file", "", "where to write the counters at release (JSON); {date} as in output");
    mission_file_ = p.string("mission", "", "mission file to store in the bag's metadata (replay needs it)");
    seed_ = p.string("seed", "", "mission seed, stored in the metadata");
    const std::string clock =
        p.string("clock", "utc",
                 "what log_time follows: utc (the wall-clock receive time; a vehicle, where the "
                 "stamps are UTC) or mission (each message's mission stamp; a simulation, so the "
                 "bag spans the mission's time, as rosbag2 with use_sim_time)");
    try {
      clock_ = dds::parse_bag_clock(clock);
    } catch (const std::invalid_argument& e) {
      throw runtime::dds::ParamError(p.source() + ": " + e.what());
    }
    bound_file_ = p.string("bound_file", "",
                           "JSON the simulator writes at its end (bound.json), stored at close as metadata sbnav_bound");
    health_readers_ = static_cast<int>(p.integer(
        "health_readers", 1, 1, 64, "readers (itself, a live bridge) its Health waits for, up to 5 s, before the first"));
    health_period_ns_ = static_cast<std::int64_t>(
        1e9 * p.number("health_period_s", 1.0, "s", 0.01, 3600.0, "Health publication period (wall clock)"));
    if (!mission_file_.empty()) {
      std::ifstream in(mission_file_);
      if (!in) throw runtime::dds::ParamError("mission: cannot read " + mission_file_);
      std::ostringstream s;
      s << in.rdbuf();
      mission_text_ = s.str();
      mission_files_ = referenced_files(mission_file_, mission_text_);
    }
    // Health on a participant of its own: the recorder's participant registers every type
    // name raw, Health's included, and one participant cannot hold two types of one name.
    health_participant_ = std::make_unique<runtime::dds::Participant>("recorder_health");
    health_ = std::make_unique<runtime::dds::HealthPublisher>(*health_participant_, "recorder");
  }

  void on_activate() override {
    const auto now_s = std::chrono::duration_cast<std::chrono::seconds>(
                           std::chrono::system_clock::now().time_since_epoch()).count();
    stats_path_ = expand_date(stats_file_, now_s);
    path_ = next_free_path(expand_date(output_, now_s));
    if (!fs::path(path_).parent_path().empty()) fs::create_directories(fs::path(path_).parent_path());
    if (!stats_path_.empty() && !fs::path(stats_path_).parent_path().empty())
      fs::create_directories(fs::path(stats_path_).parent_path());
    writer_ = recorder::mcap::open_mcap_writer(path_, options_);
    std::map<std::string, std::string> md{{"version", sbnav::version::full()},
                                          {"commit", sbnav::version::commit()}};
    if (!mission_text_.empty()) {
      md["mission_file"] = mission_file_;
      md["mission_yaml"] = mission_text_;
      // Files the mission names (a sound speed profile), so that replay can load it again.
      for (const auto& [rel, text] : mission_files_) md["mission_file:" + rel] = text;
    }
    if (!seed_.empty()) md["seed"] = seed_;
    md["clock"] = dds::to_string(clock_);
    writer_->add_metadata("sbnav", md);
    dds::RecorderOptions o;
    o.topics = topics_;
    o.exclude = exclude_;
    o.chunk_mission_ns = chunk_mission_ns_;
    o.clock = clock_;
    recorder_ = std::make_unique<dds::Recorder>(o, *writer_);
    stop_ = false;
    health_thread_ = std::thread([this] { health_loop(); });
  }

  void on_deactivate() override {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
      cv_.notify_all();
    }
    if (health_thread_.joinable()) health_thread_.join();
    // The last Health first, while the recorder still records it.
    publish_health();
    if (health_) health_->wait_for_acknowledgments(std::chrono::seconds(2));
    if (recorder_) {
      recorder_->stop();
      stats_ = recorder_->stats();
    }
    store_bound();
    try {
      if (writer_) writer_->close();
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> lock(mutex_);
      failure_ = std::string("closing the bag: ") + e.what();
    }
    write_stats();
  }

  void on_release() override {
    recorder_.reset();
    writer_.reset();
    health_.reset();
    health_participant_.reset();
  }

 private:
  void health_loop() {
    // The recorder records its own Health too: wait (briefly) until it has discovered it.
    health_->wait_for_readers(health_readers_, std::chrono::seconds(5));
    std::unique_lock<std::mutex> lock(mutex_);
    while (!stop_) {
      lock.unlock();
      publish_health();
      lock.lock();
      cv_.wait_for(lock, std::chrono::nanoseconds(health_period_ns_), [&] { return stop_.load(); });
    }
  }

  void publish_health() {
    if (!health_) return;
    const dds::RecorderStats s = recorder_ ? recorder_->stats() : dds::RecorderStats{};
    std::map<std::string, std::uint64_t> c{{"messages", s.messages}, {"bytes", s.bytes}, {"lost", s.lost},
                                           {"topics", s.topics.size()}, {"refused", s.refused.size()}};
    const std::string f = failure();
    // Recording problems reach the log (the journal on a vehicle) at warning when they appear,
    // once per Health period at most, besides Health and the stats file.
    std::lock_guard<std::mutex> said(log_mutex_);  // the Health thread and release
    if (s.lost > lost_logged_) {
      spdlog::warn("recording: {} message(s) lost on the way to the bag ({} in all)", s.lost - lost_logged_, s.lost);
      lost_logged_ = s.lost;
    }
    if (s.refused.size() > refused_logged_) {
      spdlog::warn("recording: {} topic(s) refused (not recordable); see the stats file", s.refused.size() - refused_logged_);
      refused_logged_ = s.refused.size();
    }
    if (!f.empty() && !failure_logged_) {
      spdlog::error("recording stopped: {}", f);
      failure_logged_ = true;
    }
    try {
      health_->publish(!f.empty() ? runtime::dds::HealthState::kError
                                  : s.lost > 0 ? runtime::dds::HealthState::kDegraded : runtime::dds::HealthState::kNormal,
                       c, f);
    } catch (const std::exception&) {
      // Health is best effort here; the failure is reported through failure().
    }
  }

  /// The posterior bound is known once the simulation has ended, after the last message: it
  /// goes in at close, as metadata (an MCAP metadata record may sit anywhere before the summary).
  void store_bound() {
    if (bound_file_.empty() || !writer_ || !fs::exists(bound_file_)) return;
    std::ifstream in(bound_file_);
    std::ostringstream s;
    s << in.rdbuf();
    try {
      if (in) writer_->add_metadata("sbnav_bound", {{"bound_json", s.str()}});
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> lock(mutex_);
      failure_ = std::string("storing the bound: ") + e.what();
    }
  }

  void write_stats() {
    if (stats_path_.empty()) return;
    nlohmann::json j = stats_.to_json();
    j["component"] = "recorder";
    j["bag"] = path_;
    nlohmann::json rec = nlohmann::json::object();
    for (const auto& t : stats_.topics) rec[t.topic] = t.received;
    j["recorded"] = rec;
    j["published"] = nlohmann::json::object();
    if (health_) j["published"][health_->topic()] = health_->published();
    j["received"] = nlohmann::json::object();
    const std::string f = failure();
    if (!f.empty()) j["failure"] = f;
    std::ofstream(stats_path_) << j.dump(2) << "\n";
  }

  std::mutex log_mutex_;
  std::uint64_t lost_logged_ = 0;  // publish_health(): what the log has already said
  std::size_t refused_logged_ = 0;
  bool failure_logged_ = false;
  std::string output_, path_, exclude_, stats_file_, stats_path_, mission_file_, mission_text_, seed_, bound_file_;
  dds::BagClock clock_ = dds::BagClock::kUtc;
  std::map<std::string, std::string> mission_files_;  // relative path -> text
  std::vector<std::string> topics_;
  recorder::mcap::WriterOptions options_;
  std::int64_t chunk_mission_ns_ = 1'000'000'000;
  std::int64_t health_period_ns_ = 1'000'000'000;
  int health_readers_ = 1;
  std::unique_ptr<runtime::dds::Participant> health_participant_;
  std::unique_ptr<runtime::dds::HealthPublisher> health_;
  std::unique_ptr<recorder::storage::Writer> writer_;
  std::unique_ptr<dds::Recorder> recorder_;
  dds::RecorderStats stats_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::atomic<bool> stop_{false};
  std::thread health_thread_;
  std::string failure_;
};

}  // namespace

std::unique_ptr<runtime::dds::Component> make_recorder_component() { return std::make_unique<RecorderComponent>(); }

}  // namespace sbnav::recorder
