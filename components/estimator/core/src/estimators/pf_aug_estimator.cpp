// The particle filter over the augmented state (src/pf_aug.cpp) behind the Estimator
// interface, type `pf_aug`: initialised on a disc around the prior or on a ring by its first
// range, the extra states drawn from their priors; every extra state reported by name.
#include <algorithm>
#include <cmath>

#include "sbnav/estimator/pf_aug.hpp"
#include "sbnav/estimator/registry.hpp"

namespace sbnav::estimator {
namespace {

/// The states an entry assumes: its `states:`, or (none given) speed and heading bias with the
/// priors of its DR model, as read_aug_model does for an absent section.
AugModelConfig model_of(const PfAugConfig& cfg, const DrErrorModel& dr) {
  if (cfg.states_given) return cfg.model;
  AugModelConfig m;
  m.speed_bias = {true, 0.0, dr.speed_bias_sigma_mps, 0.0};
  m.heading_bias = {true, 0.0, dr.heading_bias_sigma_rad, 0.0};
  return m;
}

class PfAugEstimator : public Estimator {
 public:
  PfAugEstimator(const PfAugConfig& cfg, const EstimatorConfig& c, const Prior& prior)
      : model_(model_of(cfg, c.dr_model)),
        dr_(c.dr_model),
        pf_(cfg.pf, model_, c.dr_model, c.seed, cfg.kernel),
        origin_m_(prior.x_m),
        p0_m2_(prior.sigma_m * prior.sigma_m * Eigen::Matrix2d::Identity()) {
    if (cfg.pf.init == PfInit::kDisc)
      pf_.init_disc(prior.x_m, cfg.pf.disc_radius_m > 0.0 ? cfg.pf.disc_radius_m : 2.0 * prior.sigma_m);
  }

  void predict(const Displacement& d) override {
    if (pf_.initialised()) pf_.predict(d);  // a ring waits for its first range
  }

  UpdateResult update(const RangeObs& obs, double z_m) override {
    if (pf_.initialised()) return pf_.correct(obs, z_m);
    UpdateResult r;
    if (!std::isfinite(obs.range_m) || !(obs.range_m > 0.0) || !std::isfinite(z_m) ||
        !obs.beacon_m.allFinite() || !(obs.sigma_m > 0.0) || !std::isfinite(obs.sigma_m)) {
      r.reason = "invalid";
      return r;
    }
    pf_.init_ring(obs, z_m);  // (a): the first range places the ring
    r.accepted = true;
    r.n_eff = pf_.moments().n_eff;
    return r;
  }

  EstimatorState estimate(const DeadReckoner& dr, std::int64_t updated_ns,
                          std::int64_t t_ns) const override {
    EstimatorState s;
    if (!pf_.initialised()) {  // plain DR until the ring is placed; the states at their priors
      s.initialised = false;
      s.x_m = origin_m_ + dr.position_at(t_ns);
      s.p_m2 = p0_m2_ + dr.cumulative_covariance(t_ns);
      report_extras(model_.initial(Eigen::Vector2d::Zero()), model_.initial_covariance(0.0), s);
      return s;
    }
    const auto& m = pf_.moments();
    AugVector x = m.mean;
    AugMatrix p = m.cov;
    const Displacement d = dr.between(updated_ns, t_ns);
    if (d.dt_s > 0.0) {  // carried to t_ns with the mean state, as an EKF's prediction
      const AugMatrix f = model_.transition_jacobian(x, d);
      p = f * p * f.transpose() + model_.process_noise(x, d, dr_);
      x = model_.predict(x, d);
    }
    s.x_m = x.head<2>();
    s.p_m2 = p.topLeftCorner<2, 2>();
    s.n_eff = m.n_eff;
    report_extras(x, p, s);
    return s;
  }

  void resume(const Checkpoint& c) override {
    if (!c.initialised) {  // still waiting for its ring: dead reckons on from the checkpoint
      origin_m_ = c.x_m;
      p0_m2_ = c.p_m2;
      return;
    }
    // A cloud around the checkpoint: position from its covariance, each extra state from its
    // checkpointed value and sigma (by name), or from its prior when the checkpoint lacks it.
    AugVector x = model_.initial(c.x_m);
    AugMatrix p = model_.initial_covariance(0.0);
    p.topLeftCorner<2, 2>() = c.p_m2;
    for (AugState st : model_.extras()) {
      const auto it = std::find_if(c.extra.begin(), c.extra.end(),
                                   [&](const ExtraState& e) { return e.name == aug_state_name(st); });
      if (it == c.extra.end() || !std::isfinite(it->value) || !std::isfinite(it->sigma)) continue;
      const int k = model_.index(st);
      x(k) = it->value;
      p(k, k) = it->sigma * it->sigma;
    }
    pf_.init_gaussian(x, p);
  }

 private:
  void report_extras(const AugVector& x, const AugMatrix& p, EstimatorState& s) const {
    for (AugState st : model_.extras()) {
      const int k = model_.index(st);
      s.extra.push_back({aug_state_name(st), x(k), std::sqrt(std::max(p(k, k), 0.0))});
    }
  }

  AugModel model_;
  DrErrorModel dr_;
  AugParticleFilter pf_;
  Eigen::Vector2d origin_m_;
  Eigen::Matrix2d p0_m2_;
};

PfAugConfig read_pf_aug(yaml::Section& p) {
  PfAugConfig c;
  PfConfig& f = c.pf;
  f.particles = static_cast<int>(p.integer("particles", 10'000, 1, 10'000'000));
  f.init = p.choice("init", "disc", {"disc", "ring"}) == "disc" ? PfInit::kDisc : PfInit::kRing;
  f.disc_radius_m = p.number("disc_radius_m", 0.0, yaml::kNonNegative);  // 0: twice the prior sigma
  f.ring_width_m = p.number("ring_width_m", 0.0, yaml::kNonNegative);
  f.resample_threshold = p.number("resample_threshold", 0.5, {0.0, 1.0, true});
  f.jitter_scale = p.number("jitter_scale", 1.0, {0.0, 10.0});
  f.jitter_max_m = p.number("jitter_max_m", 5.0, yaml::kNonNegative);
  f.outlier_prob = p.number("outlier_prob", 0.0, {0.0, 0.999});
  f.outlier_span_m = p.number("outlier_span_m", 2000.0, yaml::kPositive);
  f.sigma_floor_m = p.number("sigma_floor_m", 0.0, yaml::kNonNegative);
  const std::string k = p.choice("kernel", "shrunk", {"shrunk", "added", "none"});
  c.kernel = k == "shrunk" ? AugKernel::kShrunk : k == "added" ? AugKernel::kAdded : AugKernel::kNone;
  c.states_given = p.has("states");
  c.model = read_aug_model(p, DrErrorModel{});  // DR defaults replaced in model_of() if absent
  return c;
}

}  // namespace

EstimatorType pf_aug_estimator_type() {
  EstimatorType t;
  t.name = "pf_aug";
  t.read = [](yaml::Section& s) { return make_settings(read_pf_aug(s)); };
  t.model = [](const EstimatorConfig& c) {
    return model_of(c.settings_or_default<PfAugConfig>(), c.dr_model);
  };
  t.make = [](const EstimatorConfig& c, const Prior& prior) -> std::unique_ptr<Estimator> {
    return std::make_unique<PfAugEstimator>(c.settings_or_default<PfAugConfig>(), c, prior);
  };
  return t;
}

}  // namespace sbnav::estimator
