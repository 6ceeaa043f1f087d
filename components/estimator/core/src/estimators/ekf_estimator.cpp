// The paper's EKF (eqs. 2-8, src/ekf.cpp) behind the Estimator interface.
#include "sbnav/estimator/ekf.hpp"
#include "sbnav/estimator/registry.hpp"

namespace sbnav::estimator {
namespace {

class EkfEstimator : public Estimator {
 public:
  EkfEstimator(const EkfConfig& cfg, const Prior& prior) : ekf_(cfg) {
    ekf_.init(prior.x_m, prior.sigma_m * prior.sigma_m * Eigen::Matrix2d::Identity());
  }
  void predict(const Displacement& d) override { ekf_.predict(d); }
  UpdateResult update(const RangeObs& obs, double z_m) override { return ekf_.correct(obs, z_m); }
  EstimatorState estimate(const DeadReckoner& dr, std::int64_t updated_ns,
                          std::int64_t t_ns) const override {
    const Displacement d = dr.between(updated_ns, t_ns);
    EstimatorState s;
    s.x_m = ekf_.x() + d.d_m;
    s.p_m2 = ekf_.p() + d.cov_m2;
    return s;
  }
  void resume(const Checkpoint& c) override { ekf_.init(c.x_m, c.p_m2); }

 private:
  Ekf ekf_;
};

}  // namespace

EstimatorType ekf_estimator_type() {
  EstimatorType t;
  t.name = "ekf";
  t.read = [](yaml::Section& s) {
    EkfConfig c;
    c.gate_nis = s.number("gate_nis", 25.0, yaml::kNonNegative);
    return make_settings(c);
  };
  t.model = [](const EstimatorConfig&) { return AugModelConfig{}; };  // x, y
  t.make = [](const EstimatorConfig& c, const Prior& prior) -> std::unique_ptr<Estimator> {
    return std::make_unique<EkfEstimator>(c.settings_or_default<EkfConfig>(), prior);
  };
  return t;
}

}  // namespace sbnav::estimator
