#pragma once
// A test estimator with extra states of known values, made known at run time through
// estimator::register_estimator_type (type "extras_test"): the outputs (NavEstimate, summary.json,
// estimates.csv, checkpoints, replay, states.png) are tested without the augmented filters.
//
// Position: dead reckoning from the prior (every predict adds its displacement). Extra states
// after u accepted ranges (every valid range is accepted):
//   speed_bias_mps   value kBias0 + kBiasStep * u,  sigma kSigma0 / (1 + u)
//   range_scale      value 1 + 1e-5 * u,            sigma 1e-3
// `mode:` in its settings adds bad output for the tests of bad input: "nan" (speed_bias_mps
// NaN), "unknown_name" (a third state "mystery_state"), "too_many" (9 states, one over
// NavEstimate's bound), "long_name" (a 40-character name). resume() restarts u from the
// checkpoint's speed_bias_mps, so a resumed estimator carries on from its checkpointed extras.

#include <cmath>
#include <memory>
#include <string>

#include "sbnav/estimator/registry.hpp"

namespace sbnav::test {

inline constexpr double kBias0 = 0.01;
inline constexpr double kBiasStep = 1e-4;
inline constexpr double kSigma0 = 0.02;

struct ExtrasTestConfig {
  std::string mode = "normal";
};

class ExtrasTestEstimator : public estimator::Estimator {
 public:
  ExtrasTestEstimator(const ExtrasTestConfig& c, const estimator::Prior& prior) : cfg_(c), x_m_(prior.x_m) {
    p_m2_ = prior.sigma_m * prior.sigma_m * Eigen::Matrix2d::Identity();
  }
  void predict(const estimator::Displacement& d) override {
    x_m_ += d.d_m;
    p_m2_ += d.cov_m2;
  }
  estimator::UpdateResult update(const estimator::RangeObs& obs, double) override {
    estimator::UpdateResult r;
    r.accepted = std::isfinite(obs.range_m);
    if (r.accepted) ++u_;
    else r.reason = "invalid";
    return r;
  }
  estimator::EstimatorState estimate(const estimator::DeadReckoner& dr, std::int64_t updated_ns, std::int64_t t_ns) const override {
    const estimator::Displacement d = dr.between(updated_ns, t_ns);
    estimator::EstimatorState s;
    s.x_m = x_m_ + d.d_m;
    s.p_m2 = p_m2_ + d.cov_m2;
    const double u = static_cast<double>(u_);
    s.extra.push_back({"speed_bias_mps", cfg_.mode == "nan" ? std::nan("") : kBias0 + kBiasStep * u, kSigma0 / (1.0 + u)});
    s.extra.push_back({"range_scale", 1.0 + 1e-5 * u, 1e-3});
    if (cfg_.mode == "unknown_name") s.extra.push_back({"mystery_state", 42.0, 1.0});
    if (cfg_.mode == "long_name") s.extra.push_back({std::string(40, 'n'), 1.0, 1.0});
    if (cfg_.mode == "too_many")
      for (int i = 0; i < 7; ++i) s.extra.push_back({"filler_" + std::to_string(i), 0.0, 1.0});
    return s;
  }
  void resume(const estimator::Checkpoint& c) override {
    x_m_ = c.x_m;
    p_m2_ = c.p_m2;
    for (const auto& x : c.extra)
      if (x.name == "speed_bias_mps" && std::isfinite(x.value)) u_ = std::llround((x.value - kBias0) / kBiasStep);
  }

 private:
  ExtrasTestConfig cfg_;
  Eigen::Vector2d x_m_;
  Eigen::Matrix2d p_m2_;
  long long u_ = 0;
};

inline estimator::EstimatorType extras_test_type() {
  estimator::EstimatorType t;
  t.name = "extras_test";
  t.read = [](yaml::Section& s) {
    ExtrasTestConfig c;
    c.mode = s.choice("mode", "normal", {"normal", "nan", "unknown_name", "too_many", "long_name"});
    return estimator::make_settings(c);
  };
  t.model = [](const estimator::EstimatorConfig&) { return estimator::AugModelConfig{}; };
  t.make = [](const estimator::EstimatorConfig& c, const estimator::Prior& prior) -> std::unique_ptr<estimator::Estimator> {
    return std::make_unique<ExtrasTestEstimator>(c.settings_or_default<ExtrasTestConfig>(), prior);
  };
  return t;
}

/// Registers "extras_test" once per process (later calls do nothing).
inline void register_extras_test_type() {
  if (!estimator::find_estimator_type("extras_test")) estimator::register_estimator_type(extras_test_type());
}

}  // namespace sbnav::test
