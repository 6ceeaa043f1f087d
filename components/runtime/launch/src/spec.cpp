#include "sbnav/launch/spec.hpp"

#include <sys/stat.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <system_error>

namespace sbnav::launch {
namespace {

constexpr double kMaxSeconds = 86400.0;
constexpr long long kMaxRestarts = 1'000'000;

bool valid_name(const std::string& s) {
  if (s.empty() || s.size() > 64) return false;
  for (char c : s) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
  }
  return true;
}

bool valid_env_name(const std::string& s) {
  if (s.empty() || std::isdigit(static_cast<unsigned char>(s[0]))) return false;
  for (char c : s) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
  }
  return true;
}

bool reserved_env_name(const std::string& s) {
  return s == "SBNAV_PROCESS_NAME" || s == "SBNAV_LAUNCH_RESTART";
}

/// A YAML map with its dotted path; remembers which keys were read so that the rest can be
/// reported as unknown (the same rules as the mission loader).
class Section {
 public:
  Section(YAML::Node node, std::string path, const std::string* source)
      : node_(std::move(node)), path_(std::move(path)), source_(source) {
    if (!node_.IsMap())
      fail_at(node_.Mark(), path_,
              path_.empty() ? "launch file must be a YAML map" : "must be a map");
  }

  [[noreturn]] void fail_at(const YAML::Mark& m, const std::string& key,
                            const std::string& msg) const {
    std::ostringstream os;
    os << *source_ << ":" << (m.line + 1) << ":" << (m.column + 1) << ": '"
       << (key.empty() ? "<top>" : key) << "': " << msg;
    throw LaunchError(os.str());
  }
  [[noreturn]] void fail_key(const std::string& key, const std::string& msg) const {
    const YAML::Node n = node_[key];
    fail_at(n.IsDefined() ? n.Mark() : node_.Mark(), join(key), msg);
  }

  std::string join(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

  YAML::Node take(const std::string& key) {
    used_.insert(key);
    return node_[key];
  }

  static bool absent(const YAML::Node& n) { return !n.IsDefined() || n.IsNull(); }

  double number(const std::string& key, double def, double lo, double hi) {
    const YAML::Node n = take(key);
    if (absent(n)) return def;
    const std::string k = join(key);
    if (!n.IsScalar()) fail_at(n.Mark(), k, "must be a number");
    const std::string& s = n.Scalar();
    double v = 0.0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail_at(n.Mark(), k, "must be a number, got '" + s + "'");
    }
    if (std::isnan(v)) fail_at(n.Mark(), k, "NaN is not a valid value");
    if (!std::isfinite(v)) fail_at(n.Mark(), k, "must be finite, got '" + s + "'");
    if (v < lo || v > hi) {
      std::ostringstream os;
      os << "value " << s << " out of range: must be in [" << lo << ", " << hi << "]";
      fail_at(n.Mark(), k, os.str());
    }
    return v;
  }

  long long integer(const std::string& key, long long def, long long lo, long long hi) {
    const YAML::Node n = take(key);
    if (absent(n)) return def;
    if (!n.IsScalar()) fail_key(key, "must be an integer");
    long long v = 0;
    try {
      v = n.as<long long>();
    } catch (const YAML::Exception&) {
      fail_key(key, "must be an integer, got '" + n.Scalar() + "'");
    }
    if (v < lo || v > hi) {
      std::ostringstream os;
      os << "value " << v << " out of range: must be in [" << lo << ", " << hi << "]";
      fail_key(key, os.str());
    }
    return v;
  }

  std::string string(const std::string& key, const std::string& def, bool required = false) {
    const YAML::Node n = take(key);
    if (absent(n)) {
      if (required) fail_key(key, "required key is missing");
      return def;
    }
    if (!n.IsScalar()) fail_key(key, "must be a string");
    return n.Scalar();
  }

  std::map<std::string, std::string> env(const std::string& key) {
    const YAML::Node n = take(key);
    std::map<std::string, std::string> out;
    if (absent(n)) return out;
    if (!n.IsMap()) fail_key(key, "must be a map of NAME: value");
    for (const auto& kv : n) {
      const std::string name = kv.first.Scalar();
      const std::string k = join(key) + "." + name;
      if (!valid_env_name(name))
        fail_at(kv.first.Mark(), k, "not a valid environment variable name");
      if (reserved_env_name(name)) fail_at(kv.first.Mark(), k, "is set by the launcher");
      if (!kv.second.IsScalar()) fail_at(kv.second.Mark(), k, "must be a string");
      out[name] = kv.second.Scalar();
    }
    return out;
  }

  std::vector<std::string> words(const std::string& key) {
    const YAML::Node n = take(key);
    if (absent(n)) fail_key(key, "required key is missing");
    if (!n.IsSequence()) fail_key(key, "must be a list of words (argv)");
    if (n.size() == 0) fail_key(key, "must not be empty");
    std::vector<std::string> out;
    for (std::size_t i = 0; i < n.size(); ++i) {
      const std::string k = join(key) + "[" + std::to_string(i) + "]";
      if (!n[i].IsScalar()) fail_at(n[i].Mark(), k, "must be a string");
      out.push_back(n[i].Scalar());
    }
    if (out.front().empty()) fail_at(n[0].Mark(), join(key) + "[0]", "must not be empty");
    return out;
  }

  Section section(const std::string& key) {
    const YAML::Node n = take(key);
    if (absent(n)) return Section(YAML::Node(YAML::NodeType::Map), join(key), source_);
    if (!n.IsMap()) fail_key(key, "must be a map");
    return Section(n, join(key), source_);
  }

  std::vector<Section> sections(const std::string& key) {
    const YAML::Node n = take(key);
    if (absent(n)) fail_key(key, "required key is missing");
    if (!n.IsSequence()) fail_key(key, "must be a list");
    std::vector<Section> out;
    for (std::size_t i = 0; i < n.size(); ++i) {
      const std::string k = join(key) + "[" + std::to_string(i) + "]";
      if (!n[i].IsMap()) fail_at(n[i].Mark(), k, "must be a map");
      out.emplace_back(n[i], k, source_);
    }
    return out;
  }

  /// Reports keys that were never read.
  void done() const {
    for (const auto& kv : node_) {
      const std::string k = kv.first.Scalar();
      if (!used_.count(k)) fail_at(kv.first.Mark(), join(k), "unknown key");
    }
  }

  const YAML::Node& node() const { return node_; }

 private:
  YAML::Node node_;
  std::string path_;
  const std::string* source_;
  std::set<std::string> used_;
};

ProcessSpec read_process(Section& s) {
  ProcessSpec p;
  p.name = s.string("name", "", true);
  if (!valid_name(p.name)) s.fail_key("name", "must be 1-64 letters, digits or '_'");
  p.command = s.words("command");
  p.env = s.env("env");
  const std::string role = s.string("role", "service");
  if (role == "main") {
    p.role = Role::kMain;
  } else if (role != "service") {
    s.fail_key("role", "'" + role + "' is not one of: main, service");
  }
  {
    Section r = s.section("restart");
    p.restart.max_restarts =
        static_cast<int>(r.integer("max_restarts", p.restart.max_restarts, 0, kMaxRestarts));
    p.restart.backoff_s = r.number("backoff_s", p.restart.backoff_s, 0.0, kMaxSeconds);
    p.restart.backoff_max_s = r.number(
        "backoff_max_s", std::max(p.restart.backoff_max_s, p.restart.backoff_s), 0.0, kMaxSeconds);
    if (p.restart.backoff_max_s < p.restart.backoff_s)
      r.fail_key("backoff_max_s", "must be >= backoff_s");
    r.done();
  }
  const std::string out = s.string("output", "inherit");
  if (out == "inherit") {
    p.output = Output::kInherit;
  } else if (out == "discard") {
    p.output = Output::kDiscard;
  } else if (out.empty()) {
    s.fail_key("output", "must be inherit, discard or a file path");
  } else {
    p.output = Output::kFile;
    p.output_path = out;
  }
  s.done();
  return p;
}

LaunchSpec read(const YAML::Node& root, const std::string& source) {
  Section top(root, "", &source);
  LaunchSpec l;
  l.source = source;
  l.name = top.string("launch", "", true);
  if (!valid_name(l.name)) top.fail_key("launch", "must be 1-64 letters, digits or '_'");
  l.grace_s = top.number("grace_s", l.grace_s, 0.0, 3600.0);
  l.env = top.env("env");
  std::set<std::string> names;
  for (auto& s : top.sections("processes")) {
    l.processes.push_back(read_process(s));
    if (!names.insert(l.processes.back().name).second) s.fail_key("name", "duplicate process name");
  }
  if (l.processes.empty()) top.fail_key("processes", "needs at least one process");
  top.done();
  return l;
}

bool is_executable_file(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(path.c_str(), X_OK) == 0;
}

}  // namespace

LaunchSpec parse_launch(const std::string& yaml_text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::ParserException& e) {
    std::ostringstream os;
    os << source << ":" << (e.mark.line + 1) << ":" << (e.mark.column + 1)
       << ": YAML syntax error: " << e.msg;
    throw LaunchError(os.str());
  }
  try {
    return read(root, source);
  } catch (const YAML::Exception& e) {
    std::ostringstream os;
    os << source << ":" << (e.mark.line + 1) << ":" << (e.mark.column + 1) << ": " << e.msg;
    throw LaunchError(os.str());
  }
}

LaunchSpec load_launch(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw LaunchError(path + ": cannot open launch file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_launch(ss.str(), path);
}

void validate(const LaunchSpec& spec) {
  const std::string where = spec.source.empty() ? "launch '" + spec.name + "'" : spec.source;
  auto fail = [&](const std::string& msg) { throw LaunchError(where + ": " + msg); };
  auto check_env = [&](const std::map<std::string, std::string>& env, const std::string& key) {
    for (const auto& [k, v] : env) {
      if (!valid_env_name(k))
        fail("'" + key + "." + k + "': not a valid environment variable name");
      if (reserved_env_name(k)) fail("'" + key + "." + k + "': is set by the launcher");
    }
  };
  if (!valid_name(spec.name)) fail("'launch': must be 1-64 letters, digits or '_'");
  if (!(spec.grace_s >= 0.0 && spec.grace_s <= 3600.0)) fail("'grace_s': must be in [0, 3600]");
  check_env(spec.env, "env");
  if (spec.processes.empty()) fail("'processes': needs at least one process");
  std::set<std::string> names;
  for (std::size_t i = 0; i < spec.processes.size(); ++i) {
    const ProcessSpec& p = spec.processes[i];
    const std::string key = "processes[" + std::to_string(i) + "]";
    if (!valid_name(p.name)) fail("'" + key + ".name': must be 1-64 letters, digits or '_'");
    if (!names.insert(p.name).second) fail("'" + key + ".name': duplicate process name");
    if (p.command.empty() || p.command.front().empty())
      fail("'" + key + ".command': must not be empty");
    check_env(p.env, key + ".env");
    const RestartPolicy& r = p.restart;
    if (r.max_restarts < 0) fail("'" + key + ".restart.max_restarts': must be >= 0");
    if (!(r.backoff_s >= 0.0 && r.backoff_s <= kMaxSeconds))
      fail("'" + key + ".restart.backoff_s': must be in [0, 86400]");
    if (!(r.backoff_max_s >= r.backoff_s && r.backoff_max_s <= kMaxSeconds))
      fail("'" + key + ".restart.backoff_max_s': must be in [backoff_s, 86400]");
    if (p.output == Output::kFile && p.output_path.empty())
      fail("'" + key + ".output': empty file path");
  }
}

double backoff_delay_s(const RestartPolicy& p, int restart) {
  double d = p.backoff_s;
  for (int k = 1; k < restart && d < p.backoff_max_s; ++k) d *= 2.0;
  return std::min(d, p.backoff_max_s);
}

std::string self_executable() {
  std::string buf(4096, '\0');
  const ssize_t n = ::readlink("/proc/self/exe", buf.data(), buf.size());
  if (n <= 0 || static_cast<std::size_t>(n) >= buf.size()) {
    throw LaunchError("cannot read /proc/self/exe: " + std::system_category().message(errno));
  }
  buf.resize(static_cast<std::size_t>(n));
  return buf;
}

std::map<std::string, std::string> current_environment() {
  std::map<std::string, std::string> env;
  for (char** e = environ; e != nullptr && *e != nullptr; ++e) {
    const std::string kv = *e;
    const std::size_t eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) continue;
    env.emplace(kv.substr(0, eq), kv.substr(eq + 1));
  }
  return env;
}

std::map<std::string, std::string> process_environment(const LaunchSpec& spec, const ProcessSpec& p,
                                                       std::map<std::string, std::string> base) {
  for (const auto& [k, v] : spec.env) base[k] = v;
  for (const auto& [k, v] : p.env) base[k] = v;
  base["SBNAV_PROCESS_NAME"] = p.name;
  base.erase("SBNAV_LAUNCH_RESTART");
  return base;
}

std::vector<std::string> resolve_command(const ProcessSpec& p, const std::string& sbnav_executable,
                                         const std::string& path_env) {
  if (p.command.empty() || p.command.front().empty()) {
    throw LaunchError("process '" + p.name + "': empty command");
  }
  std::vector<std::string> argv = p.command;
  const std::string& word = argv.front();
  if (word == "sbnav") {
    argv.front() = sbnav_executable;
    if (!is_executable_file(sbnav_executable)) {
      throw LaunchError("process '" + p.name + "': sbnav executable '" + sbnav_executable +
                        "' is not executable");
    }
    return argv;
  }
  if (word.find('/') != std::string::npos) {
    if (!is_executable_file(word)) {
      throw LaunchError("process '" + p.name + "': '" + word + "' is not an executable file");
    }
    return argv;
  }
  std::size_t start = 0;
  while (start <= path_env.size()) {
    std::size_t end = path_env.find(':', start);
    if (end == std::string::npos) end = path_env.size();
    std::string dir = path_env.substr(start, end - start);
    if (dir.empty()) dir = ".";  // POSIX: an empty PATH entry is the current directory
    const std::string candidate = dir + "/" + word;
    if (is_executable_file(candidate)) {
      argv.front() = candidate;
      return argv;
    }
    start = end + 1;
  }
  throw LaunchError("process '" + p.name + "': '" + word + "' not found on PATH");
}

}  // namespace sbnav::launch
