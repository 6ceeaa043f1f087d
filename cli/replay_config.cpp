#include "replay_config.hpp"

#include <yaml-cpp/yaml.h>

#include <cctype>

#include "sbnav/common/yaml_schema.hpp"
#include "sbnav/estimator/estimator_set.hpp"
#include "sbnav/runtime/dds/topics.hpp"
#include "sbnav/sim/world.hpp"

namespace sbnav::cli {
namespace {

std::vector<std::string> split_path(const std::string& key) {
  std::vector<std::string> out;
  std::size_t start = 0;
  for (;;) {
    const auto k = key.find('.', start);
    out.push_back(key.substr(start, k == std::string::npos ? std::string::npos : k - start));
    if (k == std::string::npos) break;
    start = k + 1;
  }
  return out;
}

bool all_digits(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s)
    if (!std::isdigit(static_cast<unsigned char>(c))) return false;
  return true;
}

/// The node a list element stands for: the entry whose `name` is `part`, else index `part`.
YAML::Node list_entry(YAML::Node list, const std::string& part, const std::string& where) {
  for (std::size_t i = 0; i < list.size(); ++i) {
    YAML::Node e = list[i];
    if (e.IsMap() && e["name"] && e["name"].IsScalar() && e["name"].Scalar() == part) return e;
  }
  if (all_digits(part) && std::stoul(part) < list.size()) return list[std::stoul(part)];
  throw ReplayConfigError(where + ": no entry named '" + part + "' in the list");
}

}  // namespace

BagTopics scan_bag_topics(const std::vector<recorder::storage::ChannelStats>& channels) {
  static const std::set<std::string> sensor_streams = {"dvl", "attitude", "depth", "range"};
  BagTopics t;
  for (const auto& c : channels) {
    const auto name = runtime::dds::parse_topic_name(c.channel.topic);
    if (!name) continue;
    if (sensor_streams.count(name->stream)) {
      t.sensor_topics.insert(c.channel.topic);
      t.sensor_vehicles.insert({name->ns, name->vehicle});
    }
    if (name->stream == "sound_speed" && c.channel.schema.name == "sbnav::msg::SoundSpeedProfile")
      t.sound_speed_topics.insert(c.channel.topic);
    if (name->stream == "nav" && c.channel.schema.name == "sbnav::msg::NavEstimate")
      t.nav_channels[c.id] = c.channel.topic;
    if (name->stream == "truth" && c.channel.schema.name == "sbnav::msg::GroundTruth") {
      t.truth_channels[c.id] = c.channel.topic;
      t.truth_topics.insert(c.channel.topic);
    }
  }
  return t;
}

std::string apply_set(const std::string& yaml_text, const std::string& key_value) {
  const std::string where = "--set " + key_value;
  const auto eq = key_value.find('=');
  if (eq == std::string::npos || eq == 0) throw ReplayConfigError(where + ": expected KEY=VALUE");
  const std::vector<std::string> path = split_path(key_value.substr(0, eq));
  for (const auto& part : path)
    if (part.empty()) throw ReplayConfigError(where + ": an empty part in the key");
  YAML::Node value;
  try {
    value = YAML::Load(key_value.substr(eq + 1));
  } catch (const YAML::Exception& e) {
    throw ReplayConfigError(where + ": YAML syntax error: " + e.msg);
  }
  if (!value.IsScalar()) throw ReplayConfigError(where + ": the value must be a scalar");
  YAML::Node root = YAML::Load(yaml_text);
  // yaml-cpp nodes are handles: walking with copies and assigning the last one edits `root`.
  std::vector<YAML::Node> chain{root};
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    YAML::Node cur = chain.back();
    const std::string sub = where + " (at '" + path[i] + "')";
    if (cur.IsSequence()) {
      chain.push_back(list_entry(cur, path[i], sub));
    } else if (cur.IsMap() && cur[path[i]] && (cur[path[i]].IsMap() || cur[path[i]].IsSequence())) {
      chain.push_back(cur[path[i]]);
    } else {
      throw ReplayConfigError(sub + ": no map or list of that name in the estimators file");
    }
  }
  YAML::Node last = chain.back();
  if (last.IsSequence()) {
    throw ReplayConfigError(where + ": '" + path.back() + "' would replace a whole list entry");
  } else if (!last.IsMap()) {
    throw ReplayConfigError(where + ": not a key of the estimators file");
  }
  last[path.back()] = value;
  YAML::Emitter out;
  out << root;
  return std::string(out.c_str()) + "\n";
}

std::vector<ReplayTarget> replay_targets(const BagTopics& topics, const sim::Mission* mission,
                                         std::uint64_t seed,
                                         const std::vector<std::string>& estimators_files,
                                         const std::vector<std::string>& sets,
                                         std::vector<std::string>& notes) {
  std::vector<ReplayTarget> targets;
  if (mission) {
    for (const auto& plan : sim::plan_worlds(*mission)) {
      const std::string ns = mission->world_mode == sim::WorldMode::kShared ? "" : plan.name;
      for (const auto& a : mission->auvs) {
        ReplayTarget t;
        t.ns = ns;
        t.vehicle = a.name;
        t.estimators_yaml = sim::vehicle_estimators_yaml(
            *mission, sim::vehicle_estimators(*mission, a, seed, plan.enabled));
        t.origin = "the bag's mission";
        targets.push_back(std::move(t));
      }
    }
  }
  std::set<std::string> given;
  for (const auto& file : estimators_files) {
    std::string text;
    estimator::VehicleEstimators v;
    try {
      text = yaml::read_file(file, "estimators file");
      v = estimator::parse_vehicle_estimators(text, file);
    } catch (const std::exception& e) {
      throw ReplayConfigError(e.what());
    }
    if (!given.insert(v.vehicle).second)
      throw ReplayConfigError(file + ": a second --estimators file for vehicle '" + v.vehicle + "'");
    bool found = false;
    for (auto& t : targets) {
      if (t.vehicle != v.vehicle) continue;
      t.estimators_yaml = text;
      t.origin = file;
      found = true;
    }
    if (!mission) {
      for (const auto& [ns, vehicle] : topics.sensor_vehicles) {
        if (vehicle != v.vehicle) continue;
        ReplayTarget t;
        t.ns = ns;
        t.vehicle = vehicle;
        t.estimators_yaml = text;
        t.origin = file;
        targets.push_back(std::move(t));
        found = true;
      }
    }
    if (!found)
      throw ReplayConfigError(file + ": vehicle '" + v.vehicle + "' has no sensor topics in the bag");
  }
  if (!mission) {
    for (const auto& [ns, vehicle] : topics.sensor_vehicles)
      if (!given.count(vehicle))
        notes.push_back("vehicle " + (ns.empty() ? "" : ns + "/") + vehicle +
                        ": no estimators file and no mission in the bag: not replayed");
  }
  for (auto& t : targets) {
    t.nav_topic = runtime::dds::topic_name(t.ns, t.vehicle, "nav");
    const std::string truth = runtime::dds::topic_name(t.ns, t.vehicle, "truth");
    if (topics.truth_topics.count(truth)) t.truth_topic = truth;
    for (const auto& s : sets) t.estimators_yaml = apply_set(t.estimators_yaml, s);
    if (!sets.empty()) {
      try {
        estimator::parse_vehicle_estimators(t.estimators_yaml, "the estimators of " + t.nav_topic +
                                                             " after --set");
      } catch (const std::exception& e) {
        throw ReplayConfigError(e.what());
      }
    }
  }
  return targets;
}

}  // namespace sbnav::cli
