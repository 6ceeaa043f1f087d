#include "sbnav/estimator/registry.hpp"


#include <mutex>

namespace sbnav::estimator {

// Each defined in src/estimators/<type>.cpp.
EstimatorType dr_estimator_type();
EstimatorType ekf_estimator_type();
EstimatorType pf_estimator_type();
EstimatorType ekf_aug_estimator_type();
EstimatorType pf_aug_estimator_type();

namespace {
std::vector<EstimatorType> builtin_estimator_types() {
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

// The built-in types, then the registered ones. Registration happens at start-up, before any
// lookup runs concurrently; the mutex only keeps two registrations apart.
std::vector<EstimatorType>& all_types() {
  static std::vector<EstimatorType> all = builtin_estimator_types();
  return all;
}
std::mutex& registration_mutex() {
  static std::mutex m;
  return m;
}
}  // namespace

const std::vector<EstimatorType>& estimator_types() { return all_types(); }

void register_estimator_type(EstimatorType t) {
  std::lock_guard<std::mutex> lock(registration_mutex());
  if (t.name.empty()) throw std::invalid_argument("register_estimator_type: a type needs a name");
  if (!t.make) throw std::invalid_argument("register_estimator_type: type '" + t.name + "' has no make");
  if (find_estimator_type(t.name))
    throw std::invalid_argument("register_estimator_type: type '" + t.name + "' is already registered (known: " +
                                estimator_type_names() + ")");
  // A type without settings of its own reads none: its keys are then unknown to done().
  if (!t.read) t.read = [](yaml::Section&) -> std::shared_ptr<const EstimatorSettings> { return nullptr; };
  all_types().push_back(std::move(t));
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
