// sbnav replay: the recorded sensor topics of a bag into fresh estimators over DDS; their new
// estimates against the recorded ones. The regression test of every recorded mission.

#include <sbnav/msg/NavEstimatePubSubTypes.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "commands.hpp"
#include "estimator_component.hpp"
#include "options.hpp"
#include "sbnav/bag/mcap.hpp"
#include "sbnav/recorder/player.hpp"
#include "sbnav/recorder/recorder.hpp"
#include "sbnav/runtime/cdr.hpp"
#include "sbnav/runtime/dds.hpp"
#include "sbnav/sim/world.hpp"

namespace sbnav::cli {
namespace fs = std::filesystem;
namespace {

using Key = std::pair<std::string, std::int64_t>;  // estimator, stamp

struct Estimate {
  double x_m, y_m;
};

std::optional<msg::NavEstimate> decode_nav(rt::CdrDecoder& dec, const uint8_t* data,
                                           std::size_t size) {
  msg::NavEstimate e;
  if (!dec.decode<msg::NavEstimate, msg::NavEstimatePubSubType>(data, size, e)) return std::nullopt;
  return e;
}

std::string quoted(const std::string& s) { return nlohmann::json(s).dump(); }

}  // namespace

int cmd_replay(int argc, char** argv) {
  po::options_description desc("options");
  desc.add_options()("file", po::value<std::string>()->required(), "bag recorded by sbnav run")(
      "out", po::value<std::string>()->required(), "output folder")(
      "tolerance", po::value<double>()->default_value(0.0), "largest accepted divergence (m)")(
      "timeout", po::value<double>()->default_value(60.0), "longest wait for discovery or estimates (s)");
  po::positional_options_description pos;
  pos.add("file", 1);
  auto p = parse_options(argc, argv, "sbnav replay FILE.mcap --out DIR [--tolerance M]", desc, pos,
                         "Feeds the bag's sensor topics (dvl, attitude, depth, range) into fresh estimators\n"
                         "(one per vehicle and world of the mission stored in the bag) over DDS, records\n"
                         "their estimates in DIR/replay.mcap and reports, per estimator, the largest and RMS\n"
                         "horizontal difference from the recorded estimates (DIR/replay.json). An unchanged\n"
                         "estimator gives exactly 0. Exit status: 0 within the tolerance, 1 diverged or\n"
                         "estimates missing, 2 bad usage or a bag without a mission.");
  if (p.exit_status) return *p.exit_status;
  const fs::path out = fs::absolute(p.vm["out"].as<std::string>());
  const double tolerance = p.vm["tolerance"].as<double>();
  const auto timeout = std::chrono::milliseconds(static_cast<std::int64_t>(1000 * p.vm["timeout"].as<double>()));
  if (!(tolerance >= 0.0) || timeout.count() <= 0) {
    std::cerr << "sbnav replay: --tolerance must be >= 0 and --timeout > 0\n";
    return 2;
  }
  std::unique_ptr<bag::Reader> reader;
  try {
    reader = bag::open_mcap_reader(p.vm["file"].as<std::string>());
  } catch (const bag::BagError& e) {
    std::cerr << "sbnav replay: " << e.what() << "\n";
    return 2;
  }
  const auto md = reader->metadata();
  if (!md.count("sbnav") || !md.at("sbnav").count("mission_yaml")) {
    std::cerr << "sbnav replay: the bag has no sbnav mission metadata (record it with sbnav run, or a\n"
                 "recorder component given the mission parameter)\n";
    return 2;
  }
  fs::create_directories(out);
  const fs::path mission_path = out / "mission.yaml";
  std::ofstream(mission_path) << md.at("sbnav").at("mission_yaml");
  const auto loaded = load_mission_arg(mission_path.string());
  if (!loaded) return 2;
  const sim::Mission& m = *loaded;
  const std::string seed = md.at("sbnav").count("seed") ? md.at("sbnav").at("seed") : std::to_string(m.seed);
  // A private domain: nothing else may publish into the estimators or read their output.
  if (!std::getenv("SBNAV_DOMAIN")) ::setenv("SBNAV_DOMAIN", std::to_string(1 + (::getpid() + 97) % 200).c_str(), 1);

  // Recorded estimates, by nav topic.
  std::map<std::string, std::map<Key, Estimate>> recorded;
  std::set<std::string> sensor_topics, nav_topics;
  const std::set<std::string> sensor_streams = {"dvl", "attitude", "depth", "range"};
  std::map<bag::ChannelId, std::string> nav_channels;
  for (const auto& c : reader->channels()) {
    const auto name = rt::parse_topic_name(c.channel.topic);
    if (!name) continue;
    if (sensor_streams.count(name->stream)) sensor_topics.insert(c.channel.topic);
    if (name->stream == "nav" && c.channel.schema.name == "sbnav::msg::NavEstimate")
      nav_channels[c.id] = c.channel.topic;
  }
  rt::CdrDecoder dec;
  reader->read([&](const bag::MessageView& v) {
    auto it = nav_channels.find(v.channel);
    if (it == nav_channels.end()) return true;
    if (auto e = decode_nav(dec, v.data, v.size)) recorded[it->second][Key{e->estimator().to_string(), e->stamp_ns()}] = Estimate{e->x_m(), e->y_m()};
    return true;
  });

  // Fresh estimators, one per world and vehicle, as sbnav run starts them.
  std::vector<std::unique_ptr<rt::Component>> estimators;
  std::vector<rt::Params> params;
  std::mutex mutex;
  std::map<std::string, std::map<Key, Estimate>> replayed;
  std::vector<std::unique_ptr<rt::Reader<msg::NavEstimate, msg::NavEstimatePubSubType>>> collectors;
  rt::Participant collect("replay_collector");
  for (const auto& plan : sim::plan_worlds(m)) {
    const std::string ns = m.world_mode == sim::WorldMode::kShared ? "" : plan.name;
    for (const auto& a : m.auvs) {
      const std::string topic = rt::topic_name(ns, a.name, "nav");
      nav_topics.insert(topic);
      collectors.push_back(std::make_unique<rt::Reader<msg::NavEstimate, msg::NavEstimatePubSubType>>(
          collect, topic, [&, topic](const msg::NavEstimate& e) {
            std::lock_guard<std::mutex> lock(mutex);
            replayed[topic][Key{e.estimator().to_string(), e.stamp_ns()}] = Estimate{e.x_m(), e.y_m()};
          }));
      const fs::path estimators_file = out / ("estimators-" + (ns.empty() ? "" : ns + "_") + a.name + ".yaml");
      std::ofstream(estimators_file) << sim::vehicle_estimators_yaml(
          m, sim::vehicle_estimators(m, a, static_cast<std::uint64_t>(std::stoull(seed)), plan.enabled));
      std::ostringstream y;
      y << "estimators: " << quoted(estimators_file.string()) << "\nvehicle: " << quoted(a.name) << "\nns: " << quoted(ns)
        << "\nnav_readers: 2\nmatch_timeout_s: " << p.vm["timeout"].as<double>() << "\n";
      params.push_back(rt::Params::from_text(y.str(), "replay estimator " + topic));
      estimators.push_back(estimator::make_estimator_component());
    }
  }
  auto writer = bag::open_mcap_writer((out / "replay.mcap").string());
  writer->add_metadata("sbnav", {{"version", SBNAV_VERSION},
                                 {"mission_yaml", md.at("sbnav").at("mission_yaml")},
                                 {"seed", seed},
                                 {"replay_of", fs::absolute(p.vm["file"].as<std::string>()).string()}});
  recorder::RecorderOptions ro;
  ro.topics.assign(nav_topics.begin(), nav_topics.end());
  ro.participant_name = "replay_recorder";
  auto rec = std::make_unique<recorder::Recorder>(ro, *writer);
  int status = 0;
  std::string failure;
  try {
    for (std::size_t i = 0; i < estimators.size(); ++i) estimators[i]->configure(params[i]);
    // activate() waits for the two nav readers (collector and recorder); run them together.
    std::vector<std::thread> starts;
    std::vector<std::string> errors(estimators.size());
    for (std::size_t i = 0; i < estimators.size(); ++i)
      starts.emplace_back([&, i] {
        try {
          estimators[i]->activate();
        } catch (const std::exception& e) {
          errors[i] = e.what();
        }
      });
    for (auto& t : starts) t.join();
    for (const auto& e : errors)
      if (!e.empty()) throw std::runtime_error(e);
    recorder::PlayOptions po_;
    po_.fast = true;
    po_.topics.assign(sensor_topics.begin(), sensor_topics.end());
    po_.wait_for_readers = 1;
    po_.wait_timeout = timeout;
    po_.participant_name = "replay_player";
    const auto ps = recorder::play(*reader, po_);
    // Wait for as many estimates as were recorded (or for the estimators to fall silent).
    auto complete = [&] {
      std::lock_guard<std::mutex> lock(mutex);
      for (const auto& [t, r] : recorded)
        if (replayed[t].size() < r.size()) return false;
      return true;
    };
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (!complete() && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    std::fprintf(stderr, "replay: played %llu sensor messages in %.2f s\n",
                 static_cast<unsigned long long>(ps.published), ps.wall_s);
  } catch (const std::exception& e) {
    failure = e.what();
  }
  for (auto& e : estimators) {
    e->deactivate();
    if (failure.empty() && !e->failure().empty()) failure = e->failure();
    e->release();
  }
  rec->stop();
  writer->close();
  collectors.clear();
  if (!failure.empty()) {
    std::cerr << "sbnav replay: " << failure << "\n";
    return 1;
  }

  nlohmann::json report;
  report["bag"] = p.vm["file"].as<std::string>();
  report["tolerance_m"] = tolerance;
  nlohmann::json per = nlohmann::json::object();
  std::printf("%-36s %-4s %8s %8s %8s %12s %12s\n", "topic", "est", "recorded", "replayed", "missing", "max_m", "rms_m");
  std::lock_guard<std::mutex> lock(mutex);
  for (const auto& [topic, rec_est] : recorded) {
    std::map<std::string, std::tuple<std::uint64_t, std::uint64_t, std::uint64_t, double, double>> acc;
    for (const auto& [key, e] : rec_est) {
      auto& [n_rec, n_rep, missing, max_d, sum_sq] = acc[key.first];
      ++n_rec;
      auto it = replayed[topic].find(key);
      if (it == replayed[topic].end()) {
        ++missing;
        continue;
      }
      ++n_rep;
      const double d = std::hypot(it->second.x_m - e.x_m, it->second.y_m - e.y_m);
      max_d = std::max(max_d, d);
      sum_sq += d * d;
    }
    for (const auto& [est, a] : acc) {
      const auto& [n_rec, n_rep, missing, max_d, sum_sq] = a;
      const double rms = n_rep ? std::sqrt(sum_sq / static_cast<double>(n_rep)) : 0.0;
      per[topic][est] = {{"recorded", n_rec}, {"replayed", n_rep}, {"missing", missing},
                         {"max_divergence_m", max_d}, {"rms_divergence_m", rms}};
      std::printf("%-36s %-4s %8llu %8llu %8llu %12.3g %12.3g\n", topic.c_str(), est.c_str(),
                  static_cast<unsigned long long>(n_rec), static_cast<unsigned long long>(n_rep),
                  static_cast<unsigned long long>(missing), max_d, rms);
      if (missing > 0 || max_d > tolerance || n_rec == 0) status = 1;
    }
  }
  if (recorded.empty()) {
    std::cerr << "sbnav replay: the bag holds no recorded estimates to compare with\n";
    status = 1;
  }
  report["estimators"] = per;
  report["ok"] = status == 0;
  std::ofstream(out / "replay.json") << report.dump(2) << "\n";
  std::printf("%s: divergence %s the tolerance (%g m); wrote %s\n", status == 0 ? "ok" : "FAILED",
              status == 0 ? "within" : "beyond or estimates missing vs", tolerance, (out / "replay.json").c_str());
  return status;
}

}  // namespace sbnav::cli
