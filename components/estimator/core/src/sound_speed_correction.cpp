#include "sbnav/estimator/sound_speed_correction.hpp"

#include <yaml-cpp/yaml.h>

#include "sbnav/common/yaml_schema.hpp"

#include <filesystem>
#include <limits>
#include <stdexcept>

namespace sbnav::estimator {

SoundSpeedProfile read_profile(yaml::Section& a, const std::string& key) {
  const YAML::Node n = a.node()[key];
  if (n.IsScalar()) {
    const std::string file = a.string(key, "");
    std::filesystem::path path(file);
    if (path.is_relative() && a.source())
      path = std::filesystem::path(*a.source()).parent_path() / path;
    try {
      return load_profile_csv(path.string());
    } catch (const ProfileError& e) {
      a.fail_key(key, e.what());
    }
  }
  if (!n.IsSequence()) a.fail_key(key, "must be a CSV file name or a list of {depth_m, c_mps}");
  std::vector<SoundSpeedProfile::Point> points;
  double previous = std::numeric_limits<double>::quiet_NaN();
  for (auto& p : a.sections(key, true)) {
    SoundSpeedProfile::Point pt;
    pt.depth_m = p.required("depth_m", {});
    pt.c_mps = p.required("c_mps", {});
    const auto why = SoundSpeedProfile::check_point(pt, previous);
    if (!why.key.empty()) p.fail_key(why.key, why.message);
    previous = pt.depth_m;
    p.done();
    points.push_back(pt);
  }
  if (points.empty()) a.fail_key(key, "needs at least one point");
  return SoundSpeedProfile(std::move(points));
}

std::optional<SoundSpeedConfig> read_sound_speed(yaml::Section& r) {
  if (!r.has("sound_speed_profile")) {
    if (r.has("sound_speed_assumed_mps"))
      r.fail_key("sound_speed_assumed_mps",
                 "needs a sound_speed_profile (a CSV file, a list of {depth_m, c_mps} or ctd)");
    r.take("sound_speed_profile");
    return std::nullopt;
  }
  SoundSpeedConfig c;
  // Required: a wrong guess here biases every corrected range by the ratio, silently.
  c.assumed_mps = r.number("sound_speed_assumed_mps", 0.0, {1300.0, 1800.0}, true);
  const YAML::Node n = r.node()["sound_speed_profile"];
  if (n.IsScalar() && n.Scalar() == "ctd") {
    r.take("sound_speed_profile");
  } else {
    c.profile = std::make_shared<const SoundSpeedProfile>(read_profile(r, "sound_speed_profile"));
  }
  return c;
}

std::string ProfileTimeline::add(std::int64_t stamp_ns, const std::vector<double>& depth_m,
                                 const std::vector<double>& c_mps) {
  if (depth_m.empty()) return "no points";
  if (depth_m.size() != c_mps.size())
    return std::to_string(depth_m.size()) + " depths but " + std::to_string(c_mps.size()) + " speeds";
  if (depth_m.size() > 10000) return "more than 10000 points";
  std::vector<SoundSpeedProfile::Point> points;
  for (std::size_t i = 0; i < depth_m.size(); ++i) points.push_back({depth_m[i], c_mps[i]});
  double previous = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto why = SoundSpeedProfile::check_point(points[i], previous);
    if (!why.key.empty()) return "point " + std::to_string(i) + ": " + why.key + ": " + why.message;
    previous = points[i].depth_m;
  }
  by_stamp_[stamp_ns] = std::make_shared<const SoundSpeedProfile>(std::move(points));
  return "";
}

const SoundSpeedProfile* ProfileTimeline::at(std::int64_t t_ns) const {
  auto it = by_stamp_.upper_bound(t_ns);
  if (it == by_stamp_.begin()) return nullptr;
  return std::prev(it)->second.get();
}

void correct_for_sound_speed(const SoundSpeedConfig& c, const SoundSpeedProfile* topic,
                             double z_auv_m, RangeObs& obs) {
  const SoundSpeedProfile* p = topic ? topic : c.profile.get();
  if (!p) return;
  // The same argument order as the simulator's travel time: the same bits.
  const double scale = p->effective_mps(obs.beacon_m.z(), z_auv_m) / c.assumed_mps;
  obs.range_m *= scale;
  obs.sigma_m *= scale;
}

}  // namespace sbnav::estimator
