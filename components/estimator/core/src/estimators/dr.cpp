// Plain dead reckoning (eq. 1) from the dive point: the paper's baseline. Its covariance is N
// over the whole run, the biases correlated from the start (what DR's error really is).
#include "sbnav/estimator/registry.hpp"

namespace sbnav::estimator {
namespace {

class DrEstimator : public Estimator {
 public:
  explicit DrEstimator(const Prior& prior)
      : origin_m_(prior.x_m), p0_m2_(prior.sigma_m * prior.sigma_m * Eigen::Matrix2d::Identity()) {}

  bool uses_ranges() const override { return false; }
  void predict(const Displacement&) override {}
  UpdateResult update(const RangeObs&, double) override {
    UpdateResult r;
    r.reason = "unused";
    return r;
  }
  EstimatorState estimate(const DeadReckoner& dr, std::int64_t, std::int64_t t_ns) const override {
    EstimatorState s;
    s.x_m = origin_m_ + dr.position_at(t_ns);
    s.p_m2 = p0_m2_ + dr.cumulative_covariance(t_ns);
    return s;
  }
  void resume(const Checkpoint& c) override {
    origin_m_ = c.x_m;
    p0_m2_ = c.p_m2;
  }

 private:
  Eigen::Vector2d origin_m_;
  Eigen::Matrix2d p0_m2_;
};

}  // namespace

EstimatorType dr_estimator_type() {
  EstimatorType t;
  t.name = "dr";
  t.uses_ranges = false;
  t.read = [](yaml::Section&) -> std::shared_ptr<const EstimatorSettings> { return nullptr; };
  t.make = [](const EstimatorConfig&, const Prior& prior) -> std::unique_ptr<Estimator> {
    return std::make_unique<DrEstimator>(prior);
  };
  return t;
}

}  // namespace sbnav::estimator
