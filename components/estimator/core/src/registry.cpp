#include "sbnav/estimator/registry.hpp"

namespace sbnav::estimator {

// Each defined in src/estimators/<type>.cpp.
EstimatorType dr_estimator_type();
EstimatorType ekf_estimator_type();
EstimatorType pf_estimator_type();
EstimatorType ekf_aug_estimator_type();
EstimatorType pf_aug_estimator_type();

const std::vector<EstimatorType>& estimator_types() {
  // One line per estimator type.
  static const std::vector<EstimatorType> types = {
      dr_estimator_type(),
      ekf_estimator_type(),
      pf_estimator_type(),
      ekf_aug_estimator_type(),
      pf_aug_estimator_type(),
  };
  return types;
}

const EstimatorType* find_estimator_type(const std::string& name) {
  for (const auto& t : estimator_types())
    if (t.name == name) return &t;
  return nullptr;
}

std::string estimator_type_names() {
  std::string out;
  for (const auto& t : estimator_types()) out += (out.empty() ? "" : ", ") + t.name;
  return out;
}

std::unique_ptr<Estimator> make_estimator(const EstimatorConfig& c, const Prior& prior) {
  const EstimatorType* t = find_estimator_type(c.type);
  if (!t)
    throw UnknownEstimatorType("estimator '" + c.name + "': unknown type '" + c.type + "' (known: " +
                               estimator_type_names() + ")");
  return t->make(c, prior);
}

}  // namespace sbnav::estimator
