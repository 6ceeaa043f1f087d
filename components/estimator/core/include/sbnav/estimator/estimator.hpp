#pragma once
/// @file
/// The interface every estimator of the bank implements (plain DR, the paper's EKF and PF, and
/// whatever comes next), and the configuration it is built from. The bank owns the dead
/// reckoning: it hands each estimator the DR increment since its last update, computed with the
/// estimator's own DR error model, and the range with the sigma of the estimator's own range
/// error model. See registry.hpp for how an estimator type is made known by name.

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sbnav/estimator/dead_reckoning.hpp"
#include "sbnav/estimator/range_model.hpp"
#include "sbnav/estimator/sound_speed_correction.hpp"

namespace sbnav::estimator {

/// A state beyond the horizontal position (a sensor bias, a current), with its 1-sigma.
struct ExtraState {
  std::string name;  ///< with its unit, e.g. "speed_bias_mps"
  double value = 0.0;
  double sigma = 0.0;
};

/// What an estimator reports at an instant.
struct EstimatorState {
  Eigen::Vector2d x_m = Eigen::Vector2d::Zero();
  Eigen::Matrix2d p_m2 = Eigen::Matrix2d::Zero();
  double n_eff = 0.0;       ///< particle filters; 0 for the others
  bool initialised = true;  ///< false: not placed yet (a ring PF before its first range)
  std::vector<ExtraState> extra;  ///< empty for the paper's filters
};

/// Where an estimator stood at a checkpoint (its EstimatorState of that instant), carried by the
/// bank to the instant it resumes at.
struct Checkpoint {
  Eigen::Vector2d x_m = Eigen::Vector2d::Zero();
  Eigen::Matrix2d p_m2 = Eigen::Matrix2d::Identity();
  bool initialised = true;
  std::vector<ExtraState> extra;
};
/// The checkpoint of an estimate: what a restarted process resumes from.
inline Checkpoint checkpoint_of(const EstimatorState& s) { return {s.x_m, s.p_m2, s.initialised, s.extra}; }

/// Settings of one estimator type (EkfConfig, PfConfig, ...), held type-erased in a config.
struct EstimatorSettings {
  virtual ~EstimatorSettings() = default;
};
template <class Config>
struct SettingsOf : EstimatorSettings {
  explicit SettingsOf(Config c) : config(std::move(c)) {}
  Config config;
};
template <class Config>
std::shared_ptr<const EstimatorSettings> make_settings(Config c) {
  return std::make_shared<SettingsOf<Config>>(std::move(c));
}

/// One estimator of a bank, resolved: its models are what it assumes, its seed its own.
struct EstimatorConfig {
  std::string name;  ///< what it publishes under ("ekf", "pf10k")
  std::string type;  ///< registered type ("dr", "ekf", "pf")
  DrErrorModel dr_model;
  RangeErrorModel range_model;  ///< R_k it assumes
  std::shared_ptr<const EstimatorSettings> settings;  ///< its type's; null: the type's defaults
  std::uint64_t seed = 1;  ///< of its random stream (estimators that draw)
  /// Ranges corrected for the sound speed before update (sound_speed_correction.hpp); none:
  /// the ranges as measured.
  std::optional<SoundSpeedConfig> sound_speed;

  /// The settings as `Config`, or `Config{}` when none (or another type's) are held.
  template <class Config>
  Config settings_or_default() const {
    const auto* s = dynamic_cast<const SettingsOf<Config>*>(settings.get());
    return s ? s->config : Config{};
  }
};

/// The prior every estimator starts from (the dive point).
struct Prior {
  Eigen::Vector2d x_m = Eigen::Vector2d::Zero();
  double sigma_m = 5.0;  ///< 1-sigma, per axis
};

class Estimator {
 public:
  virtual ~Estimator() = default;

  /// False for an estimator that never uses a range (plain DR): the bank gives it none.
  virtual bool uses_ranges() const { return true; }
  /// Moves the state by the DR increment `d` (with its covariance N_k) since the last update.
  virtual void predict(const Displacement& d) = 0;
  /// Corrects with a range (`obs.sigma_m` from this estimator's range model) at AUV depth
  /// `z_m`; says whether it was used and, if not, why.
  virtual UpdateResult update(const RangeObs& obs, double z_m) = 0;
  /// The estimate at `t_ns`: `dr` is dead reckoning with this estimator's DR model, `updated_ns`
  /// the instant of its last predict/update (t_ns >= updated_ns, both covered by `dr`).
  virtual EstimatorState estimate(const DeadReckoner& dr, std::int64_t updated_ns,
                                  std::int64_t t_ns) const = 0;
  /// Starts again from a checkpoint carried to the first DR sample, whose DR position is 0.
  virtual void resume(const Checkpoint& c) = 0;
};

}  // namespace sbnav::estimator
