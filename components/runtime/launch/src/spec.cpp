#include "sbnav/runtime/launch/spec.hpp"

#include <optional>

#include <sys/stat.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include "sbnav/common/yaml_schema.hpp"

#include <cmath>
#include <fstream>
#include <limits>
#include <optional>
#include <set>
#include <sstream>
#include <system_error>

namespace sbnav::runtime::launch {
namespace {

constexpr double kMaxSeconds = 86400.0;
constexpr long long kMaxRestarts = 1'000'000;
constexpr long long kMaxStopStage = 9;

using yaml::Section;
using yaml::valid_name;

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

/// `key` as a map of environment variables.
std::map<std::string, std::string> env_map(Section& s, const std::string& key) {
  const YAML::Node n = s.take(key);
  std::map<std::string, std::string> out;
  if (!n.IsDefined() || n.IsNull()) return out;
  if (!n.IsMap()) s.fail_key(key, "must be a map of NAME: value");
  for (const auto& kv : n) {
    const std::string name = kv.first.Scalar();
    const std::string k = s.join(key) + "." + name;
    if (!valid_env_name(name)) s.fail_at(kv.first.Mark(), k, "not a valid environment variable name");
    if (reserved_env_name(name)) s.fail_at(kv.first.Mark(), k, "is set by the launcher");
    if (!kv.second.IsScalar()) s.fail_at(kv.second.Mark(), k, "must be a string");
    out[name] = kv.second.Scalar();
  }
  return out;
}

/// `${NAME}` in `word` replaced by `env`'s NAME; nullopt with `why` set when a name is unset or
/// a `${` is not closed. A `$` not followed by `{` is kept.
std::optional<std::string> expand(const std::string& word, const std::map<std::string, std::string>& env,
                                  std::string& why) {
  std::string out;
  for (std::size_t i = 0; i < word.size();) {
    if (word.compare(i, 2, "${") != 0) {
      out += word[i++];
      continue;
    }
    const std::size_t end = word.find('}', i + 2);
    if (end == std::string::npos) {
      why = "'${' without '}'";
      return std::nullopt;
    }
    const std::string name = word.substr(i + 2, end - i - 2);
    const auto it = env.find(name);
    if (it == env.end()) {
      why = "${" + name + "}: environment variable not set";
      return std::nullopt;
    }
    out += it->second;
    i = end + 1;
  }
  return out;
}

/// `key` as a non-empty argv, `${NAME}` expanded from `env`.
std::vector<std::string> words(Section& s, const std::string& key, const std::map<std::string, std::string>& env) {
  const YAML::Node n = s.take(key);
  if (!n.IsDefined() || n.IsNull()) s.fail_key(key, "required key is missing");
  if (!n.IsSequence()) s.fail_key(key, "must be a list of words (argv)");
  if (n.size() == 0) s.fail_key(key, "must not be empty");
  std::vector<std::string> out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string k = s.join(key) + "[" + std::to_string(i) + "]";
    if (!n[i].IsScalar()) s.fail_at(n[i].Mark(), k, "must be a string");
    std::string why;
    const auto w = expand(n[i].Scalar(), env, why);
    if (!w) s.fail_at(n[i].Mark(), k, why);
    out.push_back(*w);
  }
  if (out.front().empty()) s.fail_at(n[0].Mark(), s.join(key) + "[0]", "must not be empty");
  return out;
}

ProcessSpec read_process(Section& s, const std::map<std::string, std::string>& launch_env) {
  ProcessSpec p;
  p.name = s.string("name", "", true);
  if (!valid_name(p.name)) s.fail_key("name", "must be 1-64 letters, digits or '_'");
  p.env = env_map(s, "env");
  // Commands see what the process will: the launcher's environment, then the launch's, then
  // the process's own.
  std::map<std::string, std::string> env = current_environment();
  for (const auto& [k, v] : launch_env) env[k] = v;
  for (const auto& [k, v] : p.env) env[k] = v;
  p.command = words(s, "command", env);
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
  p.stop_stage = static_cast<int>(s.integer("stop_stage", 0, 0, kMaxStopStage));
  p.start_delay_s = s.number("start_delay_s", 0.0, 0.0, kMaxSeconds);
  p.enabled = s.boolean("enabled", true);
  std::string out = s.string("output", "inherit");
  {
    std::string why;
    const auto expanded = expand(out, env, why);
    if (!expanded) s.fail_key("output", why);
    out = *expanded;
  }
  if (out == "inherit") {
    p.output = Output::kInherit;
  } else if (out == "discard") {
    p.output = Output::kDiscard;
  } else if (out == "journal") {
    p.output = Output::kJournal;
  } else if (out.empty()) {
    s.fail_key("output", "must be inherit, discard, journal or a file path");
  } else {
    p.output = Output::kFile;
    p.output_path = out;
  }
  s.done();
  return p;
}

LaunchSpec read(const YAML::Node& root, const std::string& source) {
  Section top(root, "", &source, "launch file");
  LaunchSpec l;
  l.source = source;
  l.name = top.string("launch", "", true);
  if (!valid_name(l.name)) top.fail_key("launch", "must be 1-64 letters, digits or '_'");
  l.grace_s = top.number("grace_s", l.grace_s, 0.0, 3600.0);
  l.env = env_map(top, "env");
  l.unique_participant_ids = top.boolean("unique_participant_ids", l.unique_participant_ids);
  std::set<std::string> names;
  for (auto& s : top.sections("processes", true)) {
    l.processes.push_back(read_process(s, l.env));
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
  return yaml::read_document<LaunchError>(yaml_text, source,
                                          [&](const YAML::Node& root) { return read(root, source); });
}

LaunchSpec load_launch(const std::string& path) {
  return parse_launch(yaml::read_file_or<LaunchError>(path, "launch file"), path);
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
    if (p.stop_stage < 0 || p.stop_stage > kMaxStopStage)
      fail("'" + key + ".stop_stage': must be in [0, 9]");
    if (!(r.backoff_s >= 0.0 && r.backoff_s <= kMaxSeconds))
      fail("'" + key + ".restart.backoff_s': must be in [0, 86400]");
    if (!(r.backoff_max_s >= r.backoff_s && r.backoff_max_s <= kMaxSeconds))
      fail("'" + key + ".restart.backoff_max_s': must be in [backoff_s, 86400]");
    if (!(p.start_delay_s >= 0.0 && p.start_delay_s <= kMaxSeconds))
      fail("'" + key + ".start_delay_s': must be in [0, 86400]");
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

}  // namespace sbnav::runtime::launch
