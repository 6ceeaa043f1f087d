#pragma once
/// @file
/// Component base class, declared parameters, registry and container (DESIGN §8.3, §8.4).
/// A component's parameters come from its YAML section; each is declared once with unit,
/// default, range and description, and keys nobody declared are an error. Lifecycle:
/// configure -> activate -> (run until done or stopped) -> deactivate -> release; release is
/// idempotent and constructors never block.

#include <yaml-cpp/yaml.h>

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace sbnav::runtime::dds {

class ParamError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The parameters of one component, read from a YAML map.
class Params {
 public:
  static Params from_file(const std::string& path);
  static Params from_text(const std::string& text, const std::string& source);
  /// Overrides (or adds) one top-level key with a YAML scalar, as `--set key=value` on the
  /// command line: one parameter file serves several deployments. ParamError on a bad key or
  /// value; errors about the key later name the override, not the file.
  void set(const std::string& key, const std::string& value_text);

  double number(const std::string& key, double def, const std::string& unit, double lo,
                double hi, const std::string& description);
  std::int64_t integer(const std::string& key, std::int64_t def, std::int64_t lo, std::int64_t hi,
                       const std::string& description);
  std::string string(const std::string& key, const std::string& def,
                     const std::string& description, bool required = false);
  bool boolean(const std::string& key, bool def, const std::string& description);
  /// Throws ParamError naming every key that no declaration read.
  void finish() const;
  /// One line per declared parameter: key, unit, default, range, description.
  const std::vector<std::string>& declared() const { return declared_; }
  /// "key=value" of every parameter read so far, in declaration order, defaults included:
  /// what the component runs with (its log shows it).
  const std::vector<std::string>& values() const { return values_; }
  const std::string& source() const { return source_; }

 private:
  /// Marks `key` as read and runs `r` on the parameter map, turning schema errors into
  /// ParamError (naming the --set override when the key was overridden).
  template <class Read>
  auto read(const std::string& key, Read&& r);
  YAML::Node root_;
  std::string source_;
  std::set<std::string> used_;
  std::set<std::string> overridden_;
  std::vector<std::string> declared_;
  std::vector<std::string> values_;
};

enum class State { kUnconfigured, kInactive, kActive, kReleased };

class Component {
 public:
  explicit Component(std::string name) : name_(std::move(name)) {}
  virtual ~Component() = default;
  Component(const Component&) = delete;
  Component& operator=(const Component&) = delete;

  const std::string& name() const { return name_; }
  State state() const { return state_; }

  void configure(Params& p);
  void activate();
  void deactivate();
  void release();

  /// Whether the component finishes by itself (a simulator at mission end); services don't.
  virtual bool finishes() const { return false; }
  /// True once a finishing component has finished its work.
  virtual bool done() const { return false; }
  /// Non-empty when the component failed while active.
  virtual std::string failure() const { return {}; }

 protected:
  virtual void on_configure(Params& p) = 0;
  virtual void on_activate() {}
  virtual void on_deactivate() {}
  virtual void on_release() {}

 private:
  std::string name_;
  State state_ = State::kUnconfigured;
};

/// Component factories by name; built by the top-level executable (no global registry).
class Registry {
 public:
  using Factory = std::function<std::unique_ptr<Component>()>;
  void add(const std::string& name, const std::string& summary, Factory f);
  /// A renamed component's old name: make(`old_name`) warns on stderr that the name is old and
  /// makes `name`, so that launch files written for the old name still start.
  void alias(const std::string& old_name, const std::string& name);
  std::unique_ptr<Component> make(const std::string& name) const;
  std::vector<std::pair<std::string, std::string>> list() const;
  /// Old names and the components they make, by old name.
  const std::map<std::string, std::string>& aliases() const { return aliases_; }

 private:
  std::map<std::string, std::pair<std::string, Factory>> factories_;
  std::map<std::string, std::string> aliases_;
};

/// Runs several components in one process: configures and activates them in order, waits
/// until every component that finishes is done (or `stop` is set, or one fails; with none that
/// finishes, until `stop`), then deactivates and releases them in reverse order. Returns an
/// empty string or the failure.
std::string run_container(std::vector<std::pair<std::unique_ptr<Component>, Params>>& components,
                          const std::atomic<bool>& stop);

}  // namespace sbnav::runtime::dds
