// The paper's particle filter (eqs. 9-11, src/particle_filter.cpp) behind the Estimator
// interface: initialised on a disc around the prior, or on a ring by its first range.
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "sbnav/estimator/particle_filter.hpp"
#include "sbnav/estimator/registry.hpp"

namespace sbnav::estimator {
namespace {

class PfEstimator : public Estimator {
 public:
  PfEstimator(const PfConfig& cfg, std::uint64_t seed, const Prior& prior)
      : pf_(cfg, seed),
        origin_m_(prior.x_m),
        p0_m2_(prior.sigma_m * prior.sigma_m * Eigen::Matrix2d::Identity()) {
    if (cfg.init == PfInit::kDisc)
      pf_.init_disc(prior.x_m, cfg.disc_radius_m > 0.0 ? cfg.disc_radius_m : 2.0 * prior.sigma_m);
  }
  void predict(const Displacement& d) override {
    if (pf_.initialised()) pf_.predict(d);  // a ring waits for its first range
  }
  UpdateResult update(const RangeObs& obs, double z_m) override {
    if (pf_.initialised()) return pf_.correct(obs, z_m);
    pf_.init_ring(obs, z_m);  // (a): the first range places the ring
    UpdateResult r;
    r.accepted = true;
    r.n_eff = pf_.n_eff();
    return r;
  }
  EstimatorState estimate(const DeadReckoner& dr, std::int64_t updated_ns,
                          std::int64_t t_ns) const override {
    EstimatorState s;
    if (!pf_.initialised()) {  // plain DR until the ring is placed
      s.initialised = false;
      s.x_m = origin_m_ + dr.position_at(t_ns);
      s.p_m2 = p0_m2_ + dr.cumulative_covariance(t_ns);
      return s;
    }
    const Displacement d = dr.between(updated_ns, t_ns);
    s.x_m = pf_.estimate() + d.d_m;
    s.p_m2 = pf_.covariance() + d.cov_m2;
    s.n_eff = pf_.n_eff();
    return s;
  }
  void resume(const Checkpoint& c) override {
    if (!c.initialised) {  // still waiting for its ring: dead reckons on from the checkpoint
      origin_m_ = c.x_m;
      p0_m2_ = c.p_m2;
      return;
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(c.p_m2);
    const double sigma_m = std::sqrt(std::max(eig.eigenvalues().maxCoeff(), 1e-6));
    pf_.init_disc(c.x_m, 2.5 * sigma_m);
  }

 private:
  ParticleFilter pf_;
  Eigen::Vector2d origin_m_;
  Eigen::Matrix2d p0_m2_;
};

PfConfig read_pf(yaml::Section& p) {
  PfConfig c;
  c.particles = static_cast<int>(p.integer("particles", 1000, 1, 10'000'000));
  c.init = p.choice("init", "disc", {"disc", "ring"}) == "disc" ? PfInit::kDisc : PfInit::kRing;
  c.disc_radius_m = p.number("disc_radius_m", 0.0, yaml::kNonNegative);  // 0: twice the prior sigma
  c.ring_width_m = p.number("ring_width_m", 0.0, yaml::kNonNegative);
  c.resample_threshold = p.number("resample_threshold", 0.5, {0.0, 1.0, true});
  c.estimate = p.choice("estimate", "mean", {"mean", "max_weight"}) == "mean" ? PfEstimate::kMean
                                                                              : PfEstimate::kMaxWeight;
  c.max_weight_threshold = p.number("max_weight_threshold", 0.05, {0.0, 1.0, true});
  c.jitter_scale = p.number("jitter_scale", 1.0, {0.0, 100.0});
  c.jitter_max_m = p.number("jitter_max_m", 5.0, yaml::kNonNegative);
  c.outlier_prob = p.number("outlier_prob", 0.0, {0.0, 0.999});
  c.outlier_span_m = p.number("outlier_span_m", 2000.0, yaml::kPositive);
  c.sigma_floor_m = p.number("sigma_floor_m", 0.0, yaml::kNonNegative);
  return c;
}

}  // namespace

EstimatorType pf_estimator_type() {
  EstimatorType t;
  t.name = "pf";
  t.read = [](yaml::Section& s) { return make_settings(read_pf(s)); };
  t.model = [](const EstimatorConfig&) { return AugModelConfig{}; };  // x, y
  t.make = [](const EstimatorConfig& c, const Prior& prior) -> std::unique_ptr<Estimator> {
    return std::make_unique<PfEstimator>(c.settings_or_default<PfConfig>(), c.seed, prior);
  };
  return t;
}

}  // namespace sbnav::estimator
