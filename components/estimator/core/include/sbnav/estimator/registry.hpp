#pragma once
/// @file
/// Estimator types by name. Each type lives in one file under src/estimators/ that defines its
/// Estimator, the reader of its own settings and a function returning its EstimatorType; one
/// line of src/registry.cpp lists it; register_estimator_type adds one at run time (plugins,
/// tests). Nothing else in sbnav names a type: the bank, the
/// component, the simulator's reports, the renderer and the CLI go by the estimators' names.

#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "sbnav/common/yaml_schema.hpp"
#include "sbnav/estimator/aug_model.hpp"
#include "sbnav/estimator/estimator.hpp"

namespace sbnav::estimator {

struct EstimatorType {
  std::string name;  ///< as written in `type:`
  /// False for a type that never uses a range (plain DR): in per-estimator worlds it runs in
  /// every world and has none of its own.
  bool uses_ranges = true;
  /// Reads the type's own keys of an `estimators:` entry (the common ones, name, type and the
  /// models, are taken already); unknown keys are left for the caller's done().
  std::function<std::shared_ptr<const EstimatorSettings>(yaml::Section&)> read;
  std::function<std::unique_ptr<Estimator>(const EstimatorConfig&, const Prior&)> make;
  /// The state model an estimator of this type assumes, for the posterior Cramer-Rao bound:
  /// the paper's filters carry x, y only (every state off: AugModel's process noise is then N_k);
  /// the augmented filters their `states:`. Unset for a type with no bound (plain DR).
  std::function<AugModelConfig(const EstimatorConfig&)> model;
};

class UnknownEstimatorType : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// Every registered type: the built-in ones, then those added by register_estimator_type, in
/// registration order. Valid until the next registration.
const std::vector<EstimatorType>& estimator_types();
/// Makes `t` known by its name from now on: the way for estimators that are not part of sbnav
/// (a plugin, a test's estimator with known outputs) to run in banks, missions and the
/// estimator component like the built-in ones, without a line in src/registry.cpp. Register
/// before building anything that looks types up (pointers from find_estimator_type and
/// references from estimator_types() do not survive a registration). Throws
/// std::invalid_argument for an empty name, a missing `make` or a name already registered; a
/// missing `read` reads no settings.
void register_estimator_type(EstimatorType t);
/// The type called `name`, or nullptr.
const EstimatorType* find_estimator_type(const std::string& name);
/// "dr, ekf, pf": for messages.
std::string estimator_type_names();
/// Builds `c` by its type; throws UnknownEstimatorType naming the known types.
std::unique_ptr<Estimator> make_estimator(const EstimatorConfig& c, const Prior& prior);

}  // namespace sbnav::estimator
