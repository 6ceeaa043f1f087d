// `ekf_aug` (ekf_aug.hpp, src/ekf_aug.cpp) behind the Estimator interface.
//
// Settings of an `estimators:` entry:
//
//     - name: ekf_aug
//       type: ekf_aug
//       dr_model: {...}   # the sensors' own sigmas; the biases carried as states need no inflation
//       gate_nis: 25      # NIS gate (chi-square, 1 dof); 0 disables it
//       states: {...}     # read_aug_model(); absent: speed and heading bias with the resolved
//                         # DR model's bias sigmas as their priors
//
// The default priors come from the DR model the entry ends up with, known only once the bank
// resolves it, so `read` notes that `states:` was absent and `make`/`model` build the default
// from EstimatorConfig::dr_model.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>

#include "sbnav/estimator/ekf_aug.hpp"
#include "sbnav/estimator/registry.hpp"

namespace sbnav::estimator {
namespace {

AugModelConfig model_of(const EstimatorConfig& c) {
  const auto cfg = c.settings_or_default<EkfAugConfig>();
  if (cfg.states_given) return cfg.states;
  // read_aug_model's own default (its one definition), as for an entry without `states:`.
  static const std::string kSource = "ekf_aug default states";
  yaml::Section none(YAML::Node(YAML::NodeType::Map), "", &kSource);
  return read_aug_model(none, c.dr_model);
}

class EkfAugEstimator : public Estimator {
 public:
  EkfAugEstimator(const EstimatorConfig& c, const Prior& prior)
      : ekf_(model_of(c), c.dr_model, c.settings_or_default<EkfAugConfig>().gate_nis) {
    ekf_.init(prior.x_m, prior.sigma_m);
  }

  void predict(const Displacement& d) override { ekf_.predict(d); }
  UpdateResult update(const RangeObs& obs, double z_m) override { return ekf_.correct(obs, z_m); }

  EstimatorState estimate(const DeadReckoner& dr, std::int64_t updated_ns,
                          std::int64_t t_ns) const override {
    AugVector x = ekf_.x();
    AugMatrix p = ekf_.p();
    ekf_.predicted(dr.between(updated_ns, t_ns), x, p);
    EstimatorState s;
    s.x_m = x.head<2>();
    s.p_m2 = p.topLeftCorner<2, 2>();
    const AugModel& m = ekf_.model();
    for (AugState st : m.extras()) {
      const int i = m.index(st);
      s.extra.push_back({aug_state_name(st), x(i), std::sqrt(std::max(p(i, i), 0.0))});
    }
    return s;
  }

  void resume(const Checkpoint& c) override {
    // The extras by name from the checkpoint (which keeps no cross-covariances: they restart
    // uncorrelated with the position), the prior for any it does not have.
    const AugModel& m = ekf_.model();
    AugVector x = m.initial(c.x_m);
    AugMatrix p = m.initial_covariance(0.0);
    p.topLeftCorner<2, 2>() = c.p_m2;
    for (AugState st : m.extras()) {
      const int i = m.index(st);
      for (const auto& e : c.extra) {
        if (e.name != aug_state_name(st) || !std::isfinite(e.value) || !std::isfinite(e.sigma))
          continue;
        x(i) = e.value;
        p(i, i) = e.sigma * e.sigma;
      }
    }
    ekf_.set(x, p);
  }

 private:
  EkfAug ekf_;
};

}  // namespace

EstimatorType ekf_aug_estimator_type() {
  EstimatorType t;
  t.name = "ekf_aug";
  t.read = [](yaml::Section& s) {
    EkfAugConfig c;
    c.gate_nis = s.number("gate_nis", 25.0, yaml::kNonNegative);
    c.states_given = s.has("states");
    // Without `states:` this only marks the key read; the default is built at make time.
    c.states = read_aug_model(s, DrErrorModel{});
    return make_settings(c);
  };
  t.model = model_of;
  t.make = [](const EstimatorConfig& c, const Prior& prior) -> std::unique_ptr<Estimator> {
    return std::make_unique<EkfAugEstimator>(c, prior);
  };
  return t;
}

}  // namespace sbnav::estimator
