// sbnav replay: the recorded sensor topics of a bag into fresh estimators over DDS; their new
// estimates against the recorded ones, and against the truth where the bag has it. With the
// bag's own estimators it is the regression test of every recorded mission; with other ones
// (--estimators, --set) it re-runs a sea trial with other settings or filters.

#include <sbnav/msg/GroundTruthPubSubTypes.h>
#include <sbnav/msg/NavEstimatePubSubTypes.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "sbnav/common/version.hpp"
#include "bag_messages.hpp"
#include "commands.hpp"
#include "replay_extras.hpp"
#include "estimator_component.hpp"
#include "options.hpp"
#include "replay_config.hpp"
#include "sbnav/recorder/mcap/mcap.hpp"
#include "sbnav/recorder/dds/player.hpp"
#include "sbnav/recorder/dds/recorder.hpp"
#include "sbnav/runtime/dds/cdr.hpp"
#include "sbnav/runtime/dds/dds.hpp"
#include "sbnav/sim/world.hpp"

namespace sbnav::cli {
namespace fs = std::filesystem;
namespace {

using Key = std::pair<std::string, std::int64_t>;  // estimator, stamp

struct Estimate {
  double x_m, y_m;
  std::vector<estimator::ExtraState> extra;  // none for the paper's filters and for old bags
};

Estimate estimate_of(const msg::NavEstimate& e) {
  Estimate x{e.x_m(), e.y_m(), {}};
  for (const auto& s : e.extra()) x.extra.push_back({s.name().to_string(), s.value(), s.sigma()});
  return x;
}

/// Truth of one vehicle by stamp.
using Track = std::map<std::int64_t, Estimate>;

/// The truth at `t_ns`, linear between the samples around it; nullopt outside the track.
std::optional<Estimate> truth_at(const Track& track, std::int64_t t_ns) {
  auto hi = track.lower_bound(t_ns);
  if (hi == track.end()) return std::nullopt;
  if (hi->first == t_ns) return hi->second;
  if (hi == track.begin()) return std::nullopt;
  auto lo = std::prev(hi);
  const double f = static_cast<double>(t_ns - lo->first) / static_cast<double>(hi->first - lo->first);
  return Estimate{lo->second.x_m + f * (hi->second.x_m - lo->second.x_m),
                  lo->second.y_m + f * (hi->second.y_m - lo->second.y_m), {}};
}

/// Horizontal errors of one estimator's series against the truth, at every estimate instant.
nlohmann::json errors_against(const std::map<Key, Estimate>& series, const std::string& est,
                              const Track& truth) {
  std::uint64_t n = 0;
  double sum_sq = 0.0, max_m = 0.0, final_m = 0.0;
  for (const auto& [key, e] : series) {
    if (key.first != est) continue;
    const auto t = truth_at(truth, key.second);
    if (!t) continue;
    const double d = std::hypot(e.x_m - t->x_m, e.y_m - t->y_m);
    ++n;
    sum_sq += d * d;
    max_m = std::max(max_m, d);
    final_m = d;
  }
  if (n == 0) return nullptr;
  return {{"samples", n}, {"rms_m", std::sqrt(sum_sq / static_cast<double>(n))}, {"max_m", max_m},
          {"final_m", final_m}};
}


std::string quoted(const std::string& s) { return nlohmann::json(s).dump(); }

/// replay.json and the table. Unchanged estimators (the bag's own): every recorded estimate
/// must come back within `tolerance`. Changed ones: differences are reported, and only a
/// target without any estimate fails.
int report_replay(const fs::path& out, const std::string& bag, double tolerance, bool changed,
                  const std::vector<ReplayTarget>& targets,
                  std::map<std::string, std::map<Key, Estimate>>& recorded,
                  std::map<std::string, std::map<Key, Estimate>>& replayed,
                  std::map<std::string, Track>& truth, const std::vector<std::string>& notes) {
  int status = 0;
  nlohmann::json report;
  report["bag"] = bag;
  report["tolerance_m"] = tolerance;
  report["estimators_changed"] = changed;
  report["notes"] = notes;
  nlohmann::json per = nlohmann::json::object();
  std::printf("%-30s %-6s %8s %8s %8s %10s %10s %11s %11s\n", "topic", "est", "recorded", "replayed",
              "missing", "max_m", "rms_m", "err_rms_m", "rec_err_m");
  for (const auto& t : targets) {
    const auto& rec = recorded[t.nav_topic];
    const auto& rep = replayed[t.nav_topic];
    std::set<std::string> names;
    for (const auto& [k, e] : rec) names.insert(k.first);
    for (const auto& [k, e] : rep) names.insert(k.first);
    if (rep.empty()) status = 1;  // a target that produced nothing
    for (const auto& est : names) {
      std::uint64_t n_rec = 0, n_rep = 0, compared = 0, missing = 0;
      double max_d = 0.0, sum_sq = 0.0;
      std::map<std::string, double> extra_d;  // largest divergence per extra state
      for (const auto& [key, e] : rep) n_rep += key.first == est ? 1 : 0;
      for (const auto& [key, e] : rec) {
        if (key.first != est) continue;
        ++n_rec;
        const auto it = rep.find(key);
        if (it == rep.end()) {
          ++missing;
          continue;
        }
        ++compared;
        const double d = std::hypot(it->second.x_m - e.x_m, it->second.y_m - e.y_m);
        max_d = std::max(max_d, d);
        sum_sq += d * d;
        extra_divergence(e.extra, it->second.extra, extra_d);
      }
      double max_extra_d = 0.0;
      nlohmann::json extra_j = nlohmann::json::object();
      for (const auto& [name, dv] : extra_d) {
        max_extra_d = std::max(max_extra_d, dv);
        extra_j[name] = std::isfinite(dv) ? nlohmann::json(dv) : nlohmann::json("only in one of them");
      }
      const double rms = compared ? std::sqrt(sum_sq / static_cast<double>(compared)) : 0.0;
      nlohmann::json j = {{"recorded", n_rec}, {"replayed", n_rep}, {"missing", missing},
                          {"compared", compared}, {"max_divergence_m", max_d}, {"rms_divergence_m", rms},
                          {"estimators_from", t.origin}};
      // Only when an estimator has extra states: the paper's filters' entries stay as they were.
      if (!extra_d.empty()) j["max_extra_state_divergence"] = extra_j;
      double err_rms = std::nan(""), rec_err_rms = std::nan("");
      if (!t.truth_topic.empty()) {
        const Track& track = truth[t.truth_topic];
        j["errors"] = errors_against(rep, est, track);
        j["recorded_errors"] = errors_against(rec, est, track);
        if (!j["errors"].is_null()) err_rms = j["errors"]["rms_m"].get<double>();
        if (!j["recorded_errors"].is_null()) rec_err_rms = j["recorded_errors"]["rms_m"].get<double>();
      }
      per[t.nav_topic][est] = j;
      std::printf("%-30s %-6s %8llu %8llu %8llu %10.3g %10.3g %11.3g %11.3g\n", t.nav_topic.c_str(), est.c_str(),
                  static_cast<unsigned long long>(n_rec), static_cast<unsigned long long>(n_rep),
                  static_cast<unsigned long long>(missing), max_d, rms, err_rms, rec_err_rms);
      if (!changed && (missing > 0 || max_d > tolerance || !(max_extra_d <= tolerance) || n_rec == 0)) {
        status = 1;
        if (max_extra_d > tolerance)
          std::fprintf(stderr, "replay: %s %s: extra states diverge (largest %g)\n", t.nav_topic.c_str(), est.c_str(), max_extra_d);
      }
    }
  }
  if (!changed && recorded.empty()) {
    std::cerr << "sbnav replay: the bag holds no recorded estimates to compare with\n";
    status = 1;
  }
  report["estimators"] = per;
  report["ok"] = status == 0;
  std::ofstream(out / "replay.json") << report.dump(2) << "\n";
  if (changed)
    std::printf("%s: other estimators than the recorded ones (differences reported, not judged); wrote %s\n",
                status == 0 ? "ok" : "FAILED: an estimator produced nothing", (out / "replay.json").c_str());
  else
    std::printf("%s: divergence %s the tolerance (%g m); wrote %s\n", status == 0 ? "ok" : "FAILED",
                status == 0 ? "within" : "beyond or estimates missing vs", tolerance, (out / "replay.json").c_str());
  return status;
}

}  // namespace

/// The bag's sound speed profiles of the replayed vehicles, all before the sensors (and
/// acknowledged): an estimator applies each from its stamp on, whenever it came.
static void play_sound_speed_first(recorder::storage::Reader& reader, const BagTopics& topics,
                            const std::set<std::pair<std::string, std::string>>& vehicles,
                            const recorder::dds::PlayOptions& sensors) {
  recorder::dds::PlayOptions po = sensors;
  po.topics.clear();
  for (const auto& s : topics.sound_speed_topics) {
    const auto name = runtime::dds::parse_topic_name(s);
    if (vehicles.count({name->ns, name->vehicle})) po.topics.push_back(s);
  }
  if (po.topics.empty()) return;
  po.participant_name = "replay_sound_speed";
  const auto ps = recorder::dds::play(reader, po);
  std::fprintf(stderr, "replay: played %llu sound speed profiles first\n",
               static_cast<unsigned long long>(ps.published));
}

int cmd_replay(int argc, char** argv) {
  po::options_description desc("options");
  desc.add_options()("file", po::value<std::string>()->required(), "bag recorded by sbnav run or a vehicle's recorder")(
      "out", po::value<std::string>()->required(), "output folder")(
      "estimators", po::value<std::vector<std::string>>()->composing(),
      "a vehicle estimators file to run instead of the bag's (once per vehicle)")(
      "set", po::value<std::vector<std::string>>()->composing(),
      "KEY=VALUE: change the estimators files, e.g. estimators.pf.particles=3000")(
      "tolerance", po::value<double>()->default_value(0.0), "largest accepted divergence, unchanged estimators: of the position (m) and of each extra state and its sigma (in the state's unit)")(
      "timeout", po::value<double>()->default_value(60.0), "longest wait for discovery or estimates (s)");
  po::positional_options_description pos;
  pos.add("file", 1);
  auto p = parse_options(argc, argv,
                         "sbnav replay FILE.mcap --out DIR [--estimators FILE ...] [--set KEY=VALUE ...] [--tolerance M]",
                         desc, pos,
                         "Feeds the bag's sensor topics (dvl, attitude, depth, range) into fresh estimators over\n"
                         "DDS (one per vehicle and world), records their estimates in DIR/replay.mcap and reports,\n"
                         "per estimator, the largest and RMS horizontal difference from the recorded estimates\n"
                         "and, where the bag has ground truth, the errors against it (DIR/replay.json); for\n"
                         "estimators with extra states (biases, current, scales) also their largest difference.\n"
                         "Without --estimators and --set the estimators are the bag's own (from the mission it\n"
                         "carries): an unchanged estimator gives exactly 0, and a larger divergence fails.\n"
                         "--estimators FILE (a vehicle estimators file, as launch/params/auv1_estimators.yaml)\n"
                         "replaces the estimators of the vehicle it names; a vehicle's bag without a mission\n"
                         "needs one. --set KEY=VALUE changes every estimators file used (KEY: a dotted path;\n"
                         "list entries by name, e.g. estimators.pf.particles=3000, prior.sigma_m=2). With either,\n"
                         "differences are reported, not failures. Exit status: 0 ok, 1 diverged or estimates\n"
                         "missing, 2 bad usage, a bad estimators file or override, or a bag without a mission\n"
                         "and without --estimators.");
  if (p.exit_status) return *p.exit_status;
  const fs::path out = fs::absolute(p.vm["out"].as<std::string>());
  const double tolerance = p.vm["tolerance"].as<double>();
  const auto timeout = std::chrono::milliseconds(static_cast<std::int64_t>(1000 * p.vm["timeout"].as<double>()));
  const auto estimators_files =
      p.vm.count("estimators") ? p.vm["estimators"].as<std::vector<std::string>>() : std::vector<std::string>{};
  const auto sets = p.vm.count("set") ? p.vm["set"].as<std::vector<std::string>>() : std::vector<std::string>{};
  const bool changed = !estimators_files.empty() || !sets.empty();
  if (!(tolerance >= 0.0) || timeout.count() <= 0) {
    std::cerr << "sbnav replay: --tolerance must be >= 0 and --timeout > 0\n";
    return 2;
  }
  std::unique_ptr<recorder::storage::Reader> reader;
  try {
    reader = recorder::mcap::open_mcap_reader(p.vm["file"].as<std::string>());
  } catch (const recorder::storage::BagError& e) {
    std::cerr << "sbnav replay: " << e.what() << "\n";
    return 2;
  }
  const auto md = reader->metadata();
  const bool has_mission = md.count("sbnav") && md.at("sbnav").count("mission_yaml");
  if (!has_mission && estimators_files.empty()) {
    std::cerr << "sbnav replay: the bag has no sbnav mission metadata (record it with sbnav run, or a\n"
                 "recorder component given the mission parameter); give the vehicle's estimators with\n"
                 "--estimators FILE\n";
    return 2;
  }
  fs::create_directories(out);
  std::optional<sim::Mission> mission;
  std::string seed = "1";
  if (has_mission) {
    const fs::path mission_path = out / "mission.yaml";
    std::ofstream(mission_path) << md.at("sbnav").at("mission_yaml");
    // The files the mission names (a sound speed profile), stored beside it by the recorder.
    for (const auto& [key, text] : md.at("sbnav")) {
      if (key.rfind("mission_file:", 0) != 0) continue;
      const fs::path rel = fs::path(key.substr(13)).lexically_normal();
      if (rel.empty() || rel.is_absolute() || *rel.begin() == "..") {
        std::fprintf(stderr, "replay: ignored the stored file '%s' (outside the mission's folder)\n",
                     rel.c_str());
        continue;
      }
      fs::create_directories((out / rel).parent_path());
      std::ofstream(out / rel) << text;
    }
    auto loaded = load_mission_arg(mission_path.string());
    if (!loaded) return 2;
    mission = std::move(*loaded);
    seed = md.at("sbnav").count("seed") ? md.at("sbnav").at("seed") : std::to_string(mission->seed);
  }
  const BagTopics topics = scan_bag_topics(reader->channels());
  std::vector<std::string> notes;
  std::vector<ReplayTarget> targets;
  try {
    targets = replay_targets(topics, mission ? &*mission : nullptr,
                             static_cast<std::uint64_t>(std::stoull(seed)), estimators_files, sets, notes);
  } catch (const ReplayConfigError& e) {
    std::cerr << "sbnav replay: " << e.what() << "\n";
    return 2;
  }
  for (const auto& n : notes) std::fprintf(stderr, "replay: %s\n", n.c_str());
  if (targets.empty()) {
    std::cerr << "sbnav replay: nothing to replay (no vehicle with sensor topics and estimators)\n";
    return 2;
  }
  // A private domain: nothing else may publish into the estimators or read their output.
  if (!std::getenv("SBNAV_DOMAIN")) ::setenv("SBNAV_DOMAIN", std::to_string(1 + (::getpid() + 97) % 200).c_str(), 1);

  // Recorded estimates by nav topic, and the truth by truth topic.
  std::map<std::string, std::map<Key, Estimate>> recorded;
  std::map<std::string, Track> truth;
  BagMessages msgs(reader->channels());
  std::set<std::string> wanted_nav;
  for (const auto& t : targets) wanted_nav.insert(t.nav_topic);
  reader->read([&](const recorder::storage::MessageView& v) {
    if (auto it = topics.nav_channels.find(v.channel); it != topics.nav_channels.end()) {
      if (!wanted_nav.count(it->second)) return true;
      msg::NavEstimate e;
      if (msgs.nav(v, e)) recorded[it->second][Key{e.estimator().to_string(), e.stamp_ns()}] = estimate_of(e);
    } else if (auto tt = topics.truth_channels.find(v.channel); tt != topics.truth_channels.end()) {
      msg::GroundTruth g;
      if (msgs.truth(v, g)) truth[tt->second][g.stamp_ns()] = Estimate{g.x_m(), g.y_m(), {}};
    }
    return true;
  });

  // Fresh estimators, one per target.
  std::vector<std::unique_ptr<runtime::dds::Component>> estimators;
  std::vector<runtime::dds::Params> params;
  std::mutex mutex;
  std::map<std::string, std::map<Key, Estimate>> replayed;
  std::vector<std::unique_ptr<runtime::dds::Reader<msg::NavEstimate, msg::NavEstimatePubSubType>>> collectors;
  runtime::dds::Participant collect("replay_collector");
  for (const auto& t : targets) {
    const std::string topic = t.nav_topic;
    collectors.push_back(std::make_unique<runtime::dds::Reader<msg::NavEstimate, msg::NavEstimatePubSubType>>(
        collect, topic, [&, topic](const msg::NavEstimate& e) {
          std::lock_guard<std::mutex> lock(mutex);
          replayed[topic][Key{e.estimator().to_string(), e.stamp_ns()}] = estimate_of(e);
        }));
    const fs::path estimators_file = out / ("estimators-" + (t.ns.empty() ? "" : t.ns + "_") + t.vehicle + ".yaml");
    std::ofstream(estimators_file) << t.estimators_yaml;
    std::ostringstream y;
    y << "estimators: " << quoted(estimators_file.string()) << "\nvehicle: " << quoted(t.vehicle) << "\nns: " << quoted(t.ns)
      << "\nnav_readers: 2\nmatch_timeout_s: " << p.vm["timeout"].as<double>() << "\n";
    params.push_back(runtime::dds::Params::from_text(y.str(), "replay estimator " + topic));
    estimators.push_back(estimator::make_estimator_component());
  }
  auto writer = recorder::mcap::open_mcap_writer((out / "replay.mcap").string());
  std::map<std::string, std::string> replay_md = {
      {"version", sbnav::version::full()}, {"commit", sbnav::version::commit()}, {"seed", seed},
      {"replay_of", fs::absolute(p.vm["file"].as<std::string>()).string()}};
  if (has_mission) replay_md["mission_yaml"] = md.at("sbnav").at("mission_yaml");
  writer->add_metadata("sbnav", replay_md);
  recorder::dds::RecorderOptions ro;
  ro.topics.assign(wanted_nav.begin(), wanted_nav.end());
  ro.participant_name = "replay_recorder";
  auto rec = std::make_unique<recorder::dds::Recorder>(ro, *writer);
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
    recorder::dds::PlayOptions po_;
    po_.fast = true;
    std::set<std::pair<std::string, std::string>> replayed_vehicles;
    for (const auto& t : targets) replayed_vehicles.insert({t.ns, t.vehicle});
    for (const auto& s : topics.sensor_topics) {
      const auto name = runtime::dds::parse_topic_name(s);  // sensor topics are sbnav names
      if (replayed_vehicles.count({name->ns, name->vehicle})) po_.topics.push_back(s);
    }
    po_.wait_for_readers = 1;
    po_.wait_timeout = timeout;
    po_.participant_name = "replay_player";
    play_sound_speed_first(*reader, topics, replayed_vehicles, po_);
    const auto ps = recorder::dds::play(*reader, po_);
    // Wait for as many estimates as were recorded (or for the estimators to fall silent).
    std::size_t last_count = 0;
    auto last_change = std::chrono::steady_clock::now();
    auto complete = [&] {
      std::lock_guard<std::mutex> lock(mutex);
      std::size_t count = 0;
      bool all = true;
      for (const auto& t : targets) {
        const auto r = recorded.find(t.nav_topic);
        const std::size_t want = r == recorded.end() ? 0 : r->second.size();
        count += replayed[t.nav_topic].size();
        if (replayed[t.nav_topic].size() < want || (changed && replayed[t.nav_topic].empty())) all = false;
      }
      if (count != last_count) {
        last_count = count;
        last_change = std::chrono::steady_clock::now();
      }
      // Other estimators may publish fewer (or other) instants than the recorded ones: done
      // once nothing new arrived for a second.
      return all || (changed && count > 0 && std::chrono::steady_clock::now() - last_change > std::chrono::seconds(1));
    };
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (!complete() && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    std::fprintf(stderr, "replay: played %llu sensor messages in %.2f s\n",
                 static_cast<unsigned long long>(ps.published), ps.wall_s);
    if (ps.upgraded > 0)
      std::fprintf(stderr, "replay: %llu of them were recorded with an older schema (appended members at 0)\n",
                   static_cast<unsigned long long>(ps.upgraded));
    if (ps.undecodable > 0)
      failure = std::to_string(ps.undecodable) + " sensor messages did not decode with their bag schema";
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
  return report_replay(out, p.vm["file"].as<std::string>(), tolerance, changed, targets, recorded,
                       replayed, truth, notes);
}

}  // namespace sbnav::cli
