#include "sbnav/runtime/dds/component.hpp"

#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>
#include <thread>

#include "sbnav/common/log.hpp"
#include "sbnav/common/yaml_schema.hpp"

namespace sbnav::runtime::dds {

namespace {

/// The message of a schema error about `key` without its "<where>: 'key': " head, for
/// errors that must name a --set override instead of a file position.
std::string reason(const yaml::SchemaError& e, const std::string& key) {
  const std::string what = e.what();
  const std::string head = "'" + key + "': ";
  const auto k = what.find(head);
  return k == std::string::npos ? what : what.substr(k + head.size());
}

}  // namespace

// The declared-parameter reader is the schema reader of missions and launch files
// (common/yaml_schema): one implementation of types, ranges, NaN and unknown keys, and
// errors with file, line and column. Params adds what a component's flat parameter map needs
// on top: the declarations with unit and description (`--help`), and --set overrides.
Params Params::from_text(const std::string& text, const std::string& source) {
  Params p;
  p.source_ = source;
  try {
    p.root_ = yaml::parse(text, source);
  } catch (const yaml::SchemaError& e) {
    throw ParamError(e.what());
  }
  if (p.root_.IsNull()) p.root_ = YAML::Node(YAML::NodeType::Map);
  if (!p.root_.IsMap()) throw ParamError(source + ": parameters must be a YAML map");
  return p;
}

Params Params::from_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ParamError(path + ": cannot open parameter file");
  std::stringstream ss;
  ss << in.rdbuf();
  return from_text(ss.str(), path);
}

void Params::set(const std::string& key, const std::string& value_text) {
  const std::string where = "--set " + key + "=" + value_text;
  if (key.empty() || key.find_first_of(" .=:#") != std::string::npos)
    throw ParamError(where + ": not a parameter name");
  YAML::Node v;
  try {
    v = YAML::Load(value_text);
  } catch (const YAML::ParserException& e) {
    throw ParamError(where + ": YAML syntax error: " + e.msg);
  }
  if (!v.IsScalar() && !v.IsNull()) throw ParamError(where + ": the value must be a scalar");
  if (v.IsNull()) v = YAML::Node(std::string());  // `key=`: the empty string
  root_[key] = v;
  overridden_.insert(key);
}

template <class Read>
auto Params::read(const std::string& key, Read&& r) {
  used_.insert(key);
  yaml::Section section(root_, "", &source_, "parameter file");
  try {
    return r(section);
  } catch (const yaml::SchemaError& e) {
    if (overridden_.count(key)) throw ParamError("--set '" + key + "': " + reason(e, key));
    throw ParamError(e.what());
  }
}

double Params::number(const std::string& key, double def, const std::string& unit, double lo,
                      double hi, const std::string& description) {
  std::ostringstream d;
  d << key << " [" << unit << "] default " << def << ", in [" << lo << ", " << hi << "]: " << description;
  declared_.push_back(d.str());
  const double v =
      read(key, [&](yaml::Section& s) { return s.number(key, def, yaml::Limits{lo, hi, false}); });
  std::ostringstream text;
  text << key << "=" << v;
  values_.push_back(text.str());
  return v;
}

std::int64_t Params::integer(const std::string& key, std::int64_t def, std::int64_t lo,
                             std::int64_t hi, const std::string& description) {
  declared_.push_back(key + " default " + std::to_string(def) + ": " + description);
  const std::int64_t v = read(key, [&](yaml::Section& s) { return s.integer(key, def, lo, hi); });
  values_.push_back(key + "=" + std::to_string(v));
  return v;
}

std::string Params::string(const std::string& key, const std::string& def,
                           const std::string& description, bool required) {
  declared_.push_back(key + (required ? " (required)" : " default '" + def + "'") + ": " + description);
  std::string v = read(key, [&](yaml::Section& s) { return s.string(key, def, required); });
  // Keys and passwords never reach a log.
  const bool secret = key.find("psk") != std::string::npos || key.find("secret") != std::string::npos ||
                      key.find("password") != std::string::npos || key.find("key") != std::string::npos;
  values_.push_back(key + "=" + (secret && !v.empty() ? "<hidden>" : "'" + v + "'"));
  return v;
}

bool Params::boolean(const std::string& key, bool def, const std::string& description) {
  declared_.push_back(key + " default " + (def ? "true" : "false") + ": " + description);
  const bool v = read(key, [&](yaml::Section& s) { return s.boolean(key, def); });
  values_.push_back(key + "=" + (v ? "true" : "false"));
  return v;
}

void Params::finish() const {
  for (const auto& kv : root_) {
    const std::string k = kv.first.as<std::string>();
    if (!used_.count(k) && overridden_.count(k)) throw ParamError("--set '" + k + "': unknown parameter");
  }
  yaml::Section section(root_, "", &source_, "parameter file");
  for (const auto& k : used_) section.take(k);
  try {
    section.done();
  } catch (const yaml::SchemaError& e) {
    throw ParamError(e.what());
  }
}

void Component::configure(Params& p) {
  if (state_ != State::kUnconfigured) throw std::logic_error(name_ + ": configure twice");
  on_configure(p);
  p.finish();
  state_ = State::kInactive;
}

void Component::activate() {
  if (state_ != State::kInactive) throw std::logic_error(name_ + ": activate needs configure");
  on_activate();
  state_ = State::kActive;
}

void Component::deactivate() {
  if (state_ != State::kActive) return;
  on_deactivate();
  state_ = State::kInactive;
}

void Component::release() {
  if (state_ == State::kReleased) return;
  deactivate();
  on_release();
  state_ = State::kReleased;
}

void Registry::add(const std::string& name, const std::string& summary, Factory f) {
  factories_[name] = {summary, std::move(f)};
}

void Registry::alias(const std::string& old_name, const std::string& name) {
  if (factories_.count(name) == 0) throw ParamError("alias '" + old_name + "' of no component '" + name + "'");
  aliases_[old_name] = name;
}

std::unique_ptr<Component> Registry::make(const std::string& name) const {
  if (const auto a = aliases_.find(name); a != aliases_.end() && factories_.count(name) == 0) {
    spdlog::warn("component '{}' is now called '{}'; the old name still works for now, rename it "
                 "in your launch file", name, a->second);
    return make(a->second);
  }
  const auto it = factories_.find(name);
  if (it == factories_.end()) throw ParamError("no component named '" + name + "'");
  return it->second.second();
}

std::vector<std::pair<std::string, std::string>> Registry::list() const {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& [n, f] : factories_) out.emplace_back(n, f.first);
  return out;
}

std::string run_container(std::vector<std::pair<std::unique_ptr<Component>, Params>>& components,
                          const std::atomic<bool>& stop) {
  std::string failure;
  bool finished = false;
  try {
    for (auto& [c, p] : components) {
      if (c->state() == State::kUnconfigured) c->configure(p);
      std::string values;
      for (const auto& v : p.values()) values += (values.empty() ? "" : ", ") + v;
      spdlog::info("{} configured from {}: {}", c->name(), p.source(), values);
    }
    for (auto& [c, p] : components) {
      c->activate();
      spdlog::info("{} active", c->name());
    }
    for (;;) {
      bool any_finishes = false, all_done = true;
      for (auto& [c, p] : components) {
        if (const std::string f = c->failure(); !f.empty()) failure = c->name() + ": " + f;
        if (c->finishes()) {
          any_finishes = true;
          all_done = all_done && c->done();
        }
      }
      finished = any_finishes && all_done;
      if (!failure.empty() || stop.load() || finished) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  } catch (const std::exception& e) {
    failure = e.what();
  }
  if (!failure.empty()) {
    spdlog::error("failed: {}", failure);
  } else if (finished) {
    spdlog::info("finished: every component that finishes is done");
  } else {
    spdlog::info("stopping: asked to (signal)");
  }
  for (auto it = components.rbegin(); it != components.rend(); ++it) {
    try {
      it->first->release();
      spdlog::info("{} released", it->first->name());
    } catch (const std::exception& e) {
      spdlog::error("{}: release: {}", it->first->name(), e.what());
      if (failure.empty()) failure = it->first->name() + ": release: " + e.what();
    }
  }
  return failure;
}

}  // namespace sbnav::runtime::dds
