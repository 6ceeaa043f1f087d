#pragma once
// The paper's bank (dr, ekf, pf with one DR and one range model) as the core tests build it.
#include "sbnav/estimator/bank.hpp"
#include "sbnav/estimator/ekf.hpp"
#include "sbnav/estimator/particle_filter.hpp"

namespace sbnav::test {

struct PaperBank {
  bool dr = true;
  bool ekf = true;
  bool pf = true;
  estimator::DrErrorModel dr_model;
  estimator::RangeErrorModel range_model;
  estimator::EkfConfig ekf_config;
  estimator::PfConfig pf_config;
  Eigen::Vector2d initial_m = Eigen::Vector2d::Zero();
  double initial_sigma_m = 5.0;
  std::uint64_t pf_seed = 1;

  operator estimator::BankConfig() const {  // NOLINT: implicit, so that a bank takes it as is
    estimator::BankConfig c;
    c.initial_m = initial_m;
    c.initial_sigma_m = initial_sigma_m;
    auto add = [&](const char* name, std::shared_ptr<const estimator::EstimatorSettings> s, std::uint64_t seed) {
      c.estimators.push_back({name, name, dr_model, range_model, std::move(s), seed, std::nullopt});
    };
    if (dr) add("dr", nullptr, 1);
    if (ekf) add("ekf", estimator::make_settings(ekf_config), 1);
    if (pf) add("pf", estimator::make_settings(pf_config), pf_seed);
    return c;
  }
};

}  // namespace sbnav::test
