#pragma once
/// @file
/// The posterior Cramer-Rao bound (sbnav/estimator/bound.hpp) of every recorded estimator of
/// one world that has a state model (EstimatorType::model), along that world's truth, at the
/// instants the report measures errors at. The world hands it what happened; it draws no
/// random number and touches no estimate, so the estimates stay the same bits with or
/// without it.
///
/// Per AUV it integrates eq. (1), as DeadReckoner does, over the samples the AUV's sensors would
/// give without white noise (true biases, scale factor and drift in), keeping the white-noise
/// part per sensor so that each estimator's displacement gets the white_m2 its own DR model
/// assumes; one integration serves every estimator of the AUV. Each range
/// the channel delivers clean (no loss, no false or multipath reply) is applied at its
/// reception stamp, with the AUV's true position there (interpolated between the two steps
/// around it), the beacon's true position at transmission, the true range scale (true over
/// assumed effective sound speed) and the sigma of the estimator's range model.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "sbnav/estimator/aug_model.hpp"
#include "sbnav/estimator/estimator.hpp"
#include "sbnav/sim/mission.hpp"
#include "sbnav/sim/models.hpp"

namespace sbnav::sim {

/// The state model bounded for an estimator; none: no bound. The default (an empty function)
/// is the estimator type's own model (registry.hpp).
using BoundModelFn = std::function<std::optional<estimator::AugModelConfig>(const estimator::EstimatorConfig&)>;

/// The model `models` gives for `c`, or its type's when `models` is empty.
std::optional<estimator::AugModelConfig> bound_model(const BoundModelFn& models, const estimator::EstimatorConfig& c);

/// The names, with units, of a model's states: x_m, y_m, then its extra states.
std::vector<std::string> bound_state_names(const estimator::AugModel& model);

class BoundTracker {
 public:
  /// `estimators[i]`: the estimator names of AUV i to bound (the world's recorded series).
  BoundTracker(const Mission& m, std::uint64_t seed, const std::set<std::string>& enabled,
               const std::vector<std::vector<std::string>>& estimators, const BoundModelFn& models);
  ~BoundTracker();

  /// After the AUV's DR sample of `t_ns` (`sensors` just sampled `truth`).
  void dr(std::size_t auv, std::int64_t t_ns, const AuvState& truth, const DrSensorModel& sensors);
  /// A ping the channel delivered clean, received at `stamp_ns`.
  void range(std::size_t auv, std::int64_t stamp_ns, const Eigen::Vector3d& beacon_true_m,
             double range_scale);
  /// The trace of the position block of `estimator`'s bound at `t_ns`, the instant of the AUV's
  /// newest DR sample; nullopt when it has no bound.
  std::optional<double> trace_at(std::size_t auv, const std::string& estimator, std::int64_t t_ns);
  /// The bounded model's states (empty when it has no bound).
  std::vector<std::string> states(std::size_t auv, const std::string& estimator) const;

 private:
  struct Entry;
  struct Auv;
  std::vector<std::unique_ptr<Auv>> auvs_;
};

}  // namespace sbnav::sim
