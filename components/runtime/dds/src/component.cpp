#include "sbnav/runtime/component.hpp"

#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

namespace sbnav::rt {

Params Params::from_text(const std::string& text, const std::string& source) {
  Params p;
  p.source_ = source;
  try {
    p.root_ = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw ParamError(source + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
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

void Params::fail(const std::string& key, const std::string& msg) const {
  if (overridden_.count(key)) throw ParamError("--set '" + key + "': " + msg);
  const YAML::Node n = root_[key];
  const int line = n.IsDefined() ? n.Mark().line + 1 : root_.Mark().line + 1;
  throw ParamError(source_ + ":" + std::to_string(line) + ": '" + key + "': " + msg);
}

YAML::Node Params::node(const std::string& key) {
  used_.insert(key);
  return root_[key];
}

double Params::number(const std::string& key, double def, const std::string& unit, double lo,
                      double hi, const std::string& description) {
  std::ostringstream d;
  d << key << " [" << unit << "] default " << def << ", in [" << lo << ", " << hi << "]: " << description;
  declared_.push_back(d.str());
  const YAML::Node n = node(key);
  if (!n.IsDefined() || n.IsNull()) return def;
  double v = 0.0;
  try {
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    fail(key, "must be a number");
  }
  if (!std::isfinite(v) || v < lo || v > hi) fail(key, "out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return v;
}

std::int64_t Params::integer(const std::string& key, std::int64_t def, std::int64_t lo,
                             std::int64_t hi, const std::string& description) {
  declared_.push_back(key + " default " + std::to_string(def) + ": " + description);
  const YAML::Node n = node(key);
  if (!n.IsDefined() || n.IsNull()) return def;
  long long v = 0;
  try {
    v = n.as<long long>();
  } catch (const YAML::Exception&) {
    fail(key, "must be an integer");
  }
  if (v < lo || v > hi) fail(key, "out of range");
  return v;
}

std::string Params::string(const std::string& key, const std::string& def,
                           const std::string& description, bool required) {
  declared_.push_back(key + (required ? " (required)" : " default '" + def + "'") + ": " + description);
  const YAML::Node n = node(key);
  if (!n.IsDefined() || n.IsNull()) {
    if (required) fail(key, "required parameter is missing");
    return def;
  }
  if (!n.IsScalar()) fail(key, "must be a string");
  return n.Scalar();
}

bool Params::boolean(const std::string& key, bool def, const std::string& description) {
  declared_.push_back(key + " default " + (def ? "true" : "false") + ": " + description);
  const YAML::Node n = node(key);
  if (!n.IsDefined() || n.IsNull()) return def;
  try {
    return n.as<bool>();
  } catch (const YAML::Exception&) {
    fail(key, "must be true or false");
  }
}

void Params::finish() const {
  for (const auto& kv : root_) {
    const std::string k = kv.first.as<std::string>();
    if (!used_.count(k)) fail(k, "unknown parameter");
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
    std::cerr << "warning: component '" << name << "' is now called '" << a->second
              << "'; the old name still works for now, rename it in your launch file\n";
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
  try {
    for (auto& [c, p] : components)
      if (c->state() == State::kUnconfigured) c->configure(p);
    for (auto& [c, p] : components) c->activate();
    for (;;) {
      bool any_finishes = false, all_done = true;
      for (auto& [c, p] : components) {
        if (const std::string f = c->failure(); !f.empty()) failure = c->name() + ": " + f;
        if (c->finishes()) {
          any_finishes = true;
          all_done = all_done && c->done();
        }
      }
      if (!failure.empty() || stop.load() || (any_finishes && all_done)) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  } catch (const std::exception& e) {
    failure = e.what();
  }
  for (auto it = components.rbegin(); it != components.rend(); ++it) {
    try {
      it->first->release();
    } catch (const std::exception& e) {
      if (failure.empty()) failure = it->first->name() + ": release: " + e.what();
    }
  }
  return failure;
}

}  // namespace sbnav::rt
