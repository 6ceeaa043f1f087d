#include "sbnav/estimator/estimator_set.hpp"

#include <cmath>
#include <limits>

#include "sbnav/common/rng.hpp"
#include "sbnav/common/units.hpp"
#include "sbnav/estimator/registry.hpp"
#include "sbnav/estimator/sound_speed_correction.hpp"

namespace sbnav::estimator {
namespace {

using yaml::Section;

std::optional<DrErrorModel> read_dr_model(Section& s) {
  if (!s.has("dr_model")) {
    s.take("dr_model");
    return std::nullopt;
  }
  Section d = s.section("dr_model");
  DrErrorModel m;
  m.speed_sigma_mps = d.number("speed_sigma_mps", 0.05, yaml::kNonNegative);
  m.speed_bias_sigma_mps = d.number("speed_bias_sigma_mps", 0.01, yaml::kNonNegative);
  m.heading_sigma_rad = deg_to_rad(d.number("heading_sigma_deg", 0.5, {0.0, 45.0}));
  m.heading_bias_sigma_rad = deg_to_rad(d.number("heading_bias_sigma_deg", 0.1, {0.0, 45.0}));
  m.random_walk_m2ps = d.number("random_walk_m2ps", 0.0, yaml::kNonNegative);
  d.done();
  return m;
}

/// `sound_speed`: where an estimator entry's sound speed keys go; null where they are not
/// allowed (a vehicle file's shared range_model: a profile is an estimator's choice).
std::optional<RangeErrorModel> read_range_model(Section& s,
                                                std::optional<SoundSpeedConfig>* sound_speed = nullptr) {
  if (!s.has("range_model")) {
    s.take("range_model");
    return std::nullopt;
  }
  Section r = s.section("range_model");
  RangeErrorModel m;
  m.abs_sigma_m = r.number("sigma_m", 0.0, yaml::kNonNegative);
  m.fraction = r.number("fraction", 0.001, {0.0, 0.1});
  if (!(m.abs_sigma_m > 0.0 || m.fraction > 0.0)) r.fail(r.node(), "sigma_m or fraction must be > 0");
  if (sound_speed) *sound_speed = read_sound_speed(r);
  r.done();
  return m;
}

const EstimatorType& type_named(const std::string& name) {
  const EstimatorType* t = find_estimator_type(name);
  if (!t) throw UnknownEstimatorType("no estimator type '" + name + "'");
  return *t;
}

/// The map form: dr: bool, ekf: {enabled, ...}, pf: {enabled, ...}, dr_model, range_model.
std::vector<EstimatorEntry> read_map_form(Section& s) {
  const bool dr = s.boolean("dr", true);
  Section k = s.section("ekf");
  const bool ekf = k.boolean("enabled", true);
  auto ekf_settings = type_named("ekf").read(k);
  k.done();
  Section p = s.section("pf");
  const bool pf = p.boolean("enabled", true);
  auto pf_settings = type_named("pf").read(p);
  p.done();
  const auto dr_model = read_dr_model(s);
  const auto range_model = read_range_model(s);
  s.done();
  std::vector<EstimatorEntry> out;
  if (dr) out.push_back({"dr", "dr", dr_model, range_model, nullptr, std::nullopt});
  if (ekf) out.push_back({"ekf", "ekf", dr_model, range_model, ekf_settings, std::nullopt});
  if (pf) out.push_back({"pf", "pf", dr_model, range_model, pf_settings, std::nullopt});
  if (out.empty()) s.fail(s.node(), "every estimator is disabled");
  return out;
}

}  // namespace

std::vector<EstimatorEntry> read_estimators(Section& parent, const std::string& key) {
  if (!parent.has(key) || !parent.node()[key].IsSequence()) {
    Section s = parent.section(key);
    return read_map_form(s);
  }
  std::vector<EstimatorEntry> out;
  for (auto& s : parent.sections(key, true)) {
    EstimatorEntry e;
    e.name = s.string("name", "", true);
    if (!yaml::valid_name(e.name)) s.fail_key("name", "must be 1-64 letters, digits or '_'");
    for (const auto& other : out)
      if (other.name == e.name) s.fail_key("name", "duplicate estimator name '" + e.name + "'");
    e.type = s.string("type", e.name);
    const EstimatorType* t = find_estimator_type(e.type);
    if (!t)
      s.fail_key(s.has("type") ? "type" : "name",
                 "unknown estimator type '" + e.type + "' (known: " + estimator_type_names() + ")");
    e.dr_model = read_dr_model(s);
    e.range_model = read_range_model(s, &e.sound_speed);
    e.settings = t->read(s);
    s.done();
    out.push_back(std::move(e));
  }
  if (out.empty()) parent.fail_key(key, "needs at least one estimator");
  return out;
}

std::string random_stream(const std::vector<EstimatorEntry>& set, std::size_t i,
                          const std::string& vehicle) {
  for (std::size_t j = 0; j < i; ++j)
    if (set[j].type == set[i].type) return "estimator/" + set[i].name + "/" + vehicle;
  return set[i].type + "/" + vehicle;
}

BankConfig bank_config(const std::vector<EstimatorEntry>& set, const std::set<std::string>& enabled,
                       const std::string& vehicle, std::uint64_t mission_seed,
                       const DrErrorModel& vehicle_dr, const RangeErrorModel& channel_range,
                       const Prior& prior) {
  BankConfig c;
  c.initial_m = prior.x_m;
  c.initial_sigma_m = prior.sigma_m;
  for (std::size_t i = 0; i < set.size(); ++i) {
    const EstimatorEntry& e = set[i];
    if (!enabled.count(e.name)) continue;
    EstimatorConfig x;
    x.name = e.name;
    x.type = e.type;
    x.dr_model = e.dr_model.value_or(vehicle_dr);
    x.range_model = e.range_model.value_or(channel_range);
    x.settings = e.settings;
    x.sound_speed = e.sound_speed;
    x.seed = stream_seed(mission_seed, random_stream(set, i, vehicle));
    c.estimators.push_back(std::move(x));
  }
  return c;
}

BankConfig VehicleEstimators::bank() const {
  return bank_config(estimators, run, vehicle, seed, dr_model, range_model, prior);
}

namespace {

VehicleEstimators read_vehicle(const YAML::Node& root, const std::string& source) {
  Section top(root, "", &source, "estimators file");
  VehicleEstimators v;
  v.vehicle = top.string("vehicle", "");
  if (!v.vehicle.empty() && !yaml::valid_name(v.vehicle))
    top.fail_key("vehicle", "must be 1-64 letters, digits or '_'");
  v.seed = static_cast<std::uint64_t>(
      top.integer("seed", 1, 0, std::numeric_limits<std::int64_t>::max()));
  const double period_s = top.required("output_period_s", {0.0, 86400.0, true});
  v.output_period_ns = static_cast<std::int64_t>(std::llround(period_s * 1e9));
  {
    Section p = top.section("prior");
    constexpr yaml::Limits kCoord{-1e8, 1e8, false};
    const double x = p.required("x_m", kCoord);
    v.prior.x_m = {x, p.required("y_m", kCoord)};
    v.prior.sigma_m = p.number("sigma_m", 5.0, yaml::kPositive);
    p.done();
  }
  if (auto d = read_dr_model(top)) v.dr_model = *d;
  if (auto r = read_range_model(top)) v.range_model = *r;
  const bool run_given = top.has("run");
  const YAML::Node run = top.take("run");
  v.estimators = read_estimators(top, "estimators");
  if (run_given) {
    if (!run.IsSequence()) top.fail_key("run", "must be a list of estimator names");
    for (const auto& n : run) {
      const std::string name = n.IsScalar() ? n.Scalar() : "";
      bool found = false;
      for (const auto& e : v.estimators) found = found || e.name == name;
      if (!found) top.fail_at(n.Mark(), top.join("run"), "no estimator named '" + name + "'");
      v.run.insert(name);
    }
  } else {
    for (const auto& e : v.estimators) v.run.insert(e.name);
  }
  top.done();
  return v;
}

}  // namespace

VehicleEstimators parse_vehicle_estimators(const std::string& yaml_text, const std::string& source) {
  return yaml::read_document<VehicleConfigError>(
      yaml_text, source, [&](const YAML::Node& root) { return read_vehicle(root, source); });
}

VehicleEstimators load_vehicle_estimators(const std::string& path) {
  return parse_vehicle_estimators(yaml::read_file_or<VehicleConfigError>(path, "estimators file"), path);
}

}  // namespace sbnav::estimator
