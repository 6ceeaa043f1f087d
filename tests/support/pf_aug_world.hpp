#pragma once
// A paper_sim-like world driven straight into one estimator, for the tests of pf_aug that need
// what the simulator's series do not carry (the extra states at the end) or many short runs:
// the AUV goes north at 1 m/s at 500 m depth; DR samples every 0.1 s with a constant speed
// bias and heading bias plus white noise (the simulator's sensor model: measured speed =
// (1 + scale) true + bias, measured heading = true + bias); a beacon at 1 m depth on a 500 m
// circle around the AUV, 20 deg further each 50 s cycle; ranges with 0.1 % noise.
#include <Eigen/Dense>
#include <cmath>
#include <string>
#include <vector>
#include <yaml-cpp/yaml.h>

#include "sbnav/common/rng.hpp"
#include "sbnav/estimator/registry.hpp"

namespace sbnav::test {

struct AugWorld {
  double hours = 6.0;
  double speed_bias_mps = 0.01;
  double heading_bias_rad = 0.1 * 3.14159265358979323846 / 180.0;
  double speed_sigma_mps = 0.05;
  double heading_sigma_rad = 0.5 * 3.14159265358979323846 / 180.0;
  double range_fraction = 0.001;
  std::uint64_t seed = 1;  ///< of the world (the estimator has its own)
  /// A range replaced by range + outlier_m at this cycle (0: none).
  int outlier_cycle = 0;
  double outlier_m = 0.0;
};

struct AugRun {
  double rms_m = 0.0;
  double inside_95 = 0.0;
  double final_m = 0.0;
  std::vector<double> err_m;  ///< per cycle, after the update
  estimator::EstimatorState last;   ///< after the last update
  std::vector<estimator::UpdateResult> updates;
};


/// A `pf_aug` entry with the world's true sensor sigmas and `settings_yaml` (a YAML map of its
/// own keys, as in an `estimators:` entry).
inline estimator::EstimatorConfig pf_aug_config(const std::string& settings_yaml, std::uint64_t seed) {
  static const std::string source = "pf_aug test entry";
  yaml::Section s(YAML::Load(settings_yaml), "pf_aug", &source);
  estimator::EstimatorConfig c;
  c.name = "pf_aug";
  c.type = "pf_aug";
  c.seed = seed;
  c.dr_model.speed_sigma_mps = 0.05;
  c.dr_model.speed_bias_sigma_mps = 0.01;
  c.dr_model.heading_sigma_rad = 0.5 * 3.14159265358979323846 / 180.0;
  c.dr_model.heading_bias_sigma_rad = 0.1 * 3.14159265358979323846 / 180.0;
  c.range_model.abs_sigma_m = 0.0;
  c.range_model.fraction = 0.001;
  c.settings = estimator::find_estimator_type("pf_aug")->read(s);
  s.done();
  return c;
}

/// Runs `c` through the world.
inline AugRun run_aug_world(const estimator::EstimatorConfig& c, const AugWorld& w) {
  Rng rng(w.seed);
  estimator::DeadReckoner dr(c.dr_model);
  estimator::Prior prior;
  prior.x_m = Eigen::Vector2d::Zero();
  prior.sigma_m = 1.0;
  auto e = estimator::make_estimator(c, prior);
  const std::int64_t step_ns = 100'000'000, cycle_ns = 50'000'000'000;
  const auto end_ns = static_cast<std::int64_t>(w.hours * 3600.0) * 1'000'000'000;
  const double z_m = 500.0;
  Eigen::Vector2d truth = Eigen::Vector2d::Zero();
  AugRun out;
  std::int64_t last_ns = 0;
  double sum2 = 0.0;
  int inside = 0, cycles = 0;
  for (std::int64_t t = 0; t <= end_ns; t += step_ns) {
    if (t > 0) truth.x() += 0.1;  // 1 m/s north
    estimator::DrSample s;
    s.stamp_ns = t;
    s.speed_mps = 1.0 + w.speed_bias_mps + w.speed_sigma_mps * rng.normal();
    s.heading_rad = w.heading_bias_rad + w.heading_sigma_rad * rng.normal();
    s.depth_m = z_m;
    dr.add(s);
    if (t == 0 || t % cycle_ns != 0) continue;
    ++cycles;
    const double a = 20.0 * 3.14159265358979323846 / 180.0 * cycles;
    estimator::RangeObs obs;
    obs.stamp_ns = t;
    obs.beacon_m = {truth.x() + 500.0 * std::cos(a), truth.y() + 500.0 * std::sin(a), 1.0};
    const double slant = estimator::expected_range(truth, z_m, obs.beacon_m);
    obs.range_m = slant * (1.0 + w.range_fraction * rng.normal());
    if (cycles == w.outlier_cycle) obs.range_m += w.outlier_m;
    obs.sigma_m = c.range_model.sigma_at(obs.range_m);
    e->predict(dr.between(last_ns, t));
    out.updates.push_back(e->update(obs, z_m));
    last_ns = t;
    out.last = e->estimate(dr, t, t);
    const Eigen::Vector2d err = out.last.x_m - truth;
    out.err_m.push_back(err.norm());
    sum2 += err.squaredNorm();
    if (out.last.p_m2.determinant() > 0.0 && err.dot(out.last.p_m2.inverse() * err) <= 5.991) ++inside;
    out.final_m = err.norm();
  }
  out.rms_m = std::sqrt(sum2 / cycles);
  out.inside_95 = static_cast<double>(inside) / cycles;
  return out;
}

}  // namespace sbnav::test
