#include "sbnav/sim/shard.hpp"

#include <openssl/evp.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <map>

namespace sbnav::sim {
namespace {

constexpr const char* kFormat = "sbnav sweep shard 1";
constexpr std::size_t kMaxShards = 1000000;

std::size_t parse_count(const std::string& s, const std::string& arg, const char* what) {
  if (s.empty() || s.size() > 7 ||
      !std::all_of(s.begin(), s.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)); }))
    throw ShardError("--shard '" + arg + "': " + what + " must be a whole number (K/N, e.g. 2/8)");
  return std::stoul(s);
}

std::string join_numbers(const std::vector<std::size_t>& v, std::size_t n) {
  std::string s;
  for (std::size_t x : v) s += (s.empty() ? "" : ", ") + std::to_string(x) + "/" + std::to_string(n);
  return s;
}

std::string short_hash(const std::string& h) { return h.substr(0, 12); }

/// In what `b` differs from `a`, or "" when they are one study.
std::string difference(const StudyId& a, const StudyId& b) {
  std::string d;
  auto add = [&](const std::string& x) { d += (d.empty() ? "" : "; ") + x; };
  if (a.mission != b.mission) add("mission '" + b.mission + "' vs '" + a.mission + "'");
  if (a.mission_sha256 != b.mission_sha256)
    add("mission text (sha256 " + short_hash(b.mission_sha256) + " vs " + short_hash(a.mission_sha256) + ")");
  StudyId ga = a, gb = b;
  ga.mission = gb.mission = "";
  ga.mission_sha256 = gb.mission_sha256 = "";
  ga.seeds = gb.seeds = {};
  ga.code_version = gb.code_version = ga.code_commit = gb.code_commit = "";
  ga.code_dirty = gb.code_dirty = false;
  if (!(ga == gb)) add("grid (" + study_id_json(b)["grid"].dump() + " vs " + study_id_json(a)["grid"].dump() + ")");
  if (a.seeds != b.seeds)
    add("seeds (" + std::to_string(b.seeds.size()) + " from " + (b.seeds.empty() ? "-" : std::to_string(b.seeds.front())) +
        " vs " + std::to_string(a.seeds.size()) + " from " + (a.seeds.empty() ? "-" : std::to_string(a.seeds.front())) + ")");
  if (a.code_version != b.code_version || a.code_commit != b.code_commit || a.code_dirty != b.code_dirty)
    add("code version (" + b.code_version + " " + b.code_commit + (b.code_dirty ? " dirty" : "") + " vs " +
        a.code_version + " " + a.code_commit + (a.code_dirty ? " dirty" : "") + ")");
  return d;
}

}  // namespace

ShardSpec parse_shard_arg(const std::string& arg) {
  const auto slash = arg.find('/');
  if (slash == std::string::npos) throw ShardError("--shard '" + arg + "': expected K/N, e.g. 2/8");
  ShardSpec s;
  s.k = parse_count(arg.substr(0, slash), arg, "K");
  s.n = parse_count(arg.substr(slash + 1), arg, "N");
  if (s.n < 1 || s.n > kMaxShards)
    throw ShardError("--shard '" + arg + "': N must be in 1.." + std::to_string(kMaxShards));
  if (s.k < 1 || s.k > s.n)
    throw ShardError("--shard '" + arg + "': K must be in 1..N (shards are numbered from 1)");
  return s;
}

std::vector<std::size_t> shard_runs(std::size_t total_runs, ShardSpec s) {
  std::vector<std::size_t> out;
  for (std::size_t r = s.k - 1; r < total_runs; r += s.n) out.push_back(r);
  return out;
}

std::string shard_file_name(ShardSpec s) {
  return "shard-" + std::to_string(s.k) + "-of-" + std::to_string(s.n) + ".json";
}

std::string sha256_hex(const std::string& text) {
  unsigned char md[EVP_MAX_MD_SIZE];
  unsigned int len = 0;
  if (EVP_Digest(text.data(), text.size(), md, &len, EVP_sha256(), nullptr) != 1)
    throw std::runtime_error("SHA-256 failed");
  std::string hex;
  char b[3];
  for (unsigned int i = 0; i < len; ++i) {
    std::snprintf(b, sizeof b, "%02x", md[i]);
    hex += b;
  }
  return hex;
}

nlohmann::json study_id_json(const StudyId& id) {
  nlohmann::json grid = nlohmann::json::array();
  for (const auto& a : id.grid) grid.push_back({{"key", a.key}, {"values", a.values}});
  return {{"mission", id.mission},       {"mission_sha256", id.mission_sha256},
          {"grid", grid},                {"seeds", id.seeds},
          {"code_version", id.code_version}, {"code_commit", id.code_commit},
          {"code_dirty", id.code_dirty}};
}

StudyId study_id_from_json(const nlohmann::json& j, const std::string& what) {
  try {
    StudyId id;
    id.mission = j.at("mission").get<std::string>();
    id.mission_sha256 = j.at("mission_sha256").get<std::string>();
    for (const auto& a : j.at("grid"))
      id.grid.push_back({a.at("key").get<std::string>(), a.at("values").get<std::vector<std::string>>()});
    id.seeds = j.at("seeds").get<std::vector<std::uint64_t>>();
    id.code_version = j.at("code_version").get<std::string>();
    id.code_commit = j.at("code_commit").get<std::string>();
    id.code_dirty = j.at("code_dirty").get<bool>();
    for (const auto& a : id.grid)
      if (a.values.empty()) throw ShardError(what + ": grid key '" + a.key + "' has no values");
    if (id.seeds.empty()) throw ShardError(what + ": no seeds");
    return id;
  } catch (const nlohmann::json::exception& e) {
    throw ShardError(what + ": not a sweep shard's study (" + e.what() + ")");
  }
}

nlohmann::json shard_json(const StudyId& id, ShardSpec s, const std::vector<std::size_t>& runs,
                          const std::vector<nlohmann::json>& summaries, double wall_s) {
  if (runs.size() != summaries.size()) throw std::invalid_argument("shard_json: runs and summaries differ in size");
  nlohmann::json j;
  j["format"] = kFormat;
  j["study"] = study_id_json(id);
  j["shard"] = {{"k", s.k}, {"n", s.n}, {"assignment", "round robin: run r in shard r mod N + 1"}};
  j["wall_s"] = wall_s;
  nlohmann::json rs = nlohmann::json::array();
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const RunRef ref = run_ref(id, runs[i]);
    rs.push_back({{"run", runs[i]}, {"point", ref.point}, {"seed", ref.seed}, {"summary", summaries[i]}});
  }
  j["runs"] = rs;
  return j;
}

MergedStudy merge_shards(const std::vector<std::pair<std::string, nlohmann::json>>& shards) {
  if (shards.empty()) throw ShardError("no shard files to merge");
  struct Read {
    std::string name;
    StudyId id;
    ShardSpec spec;
    const nlohmann::json* runs;
    double wall_s;
  };
  std::vector<Read> read;
  for (const auto& [name, j] : shards) {
    if (!j.is_object() || !j.contains("format") || j["format"] != kFormat)
      throw ShardError(name + ": not a sweep shard file (no \"format\": \"" + std::string(kFormat) + "\")");
    Read r;
    r.name = name;
    r.id = study_id_from_json(j.value("study", nlohmann::json()), name);
    try {
      r.spec.k = j.at("shard").at("k").get<std::size_t>();
      r.spec.n = j.at("shard").at("n").get<std::size_t>();
      r.wall_s = j.at("wall_s").get<double>();
      if (!j.at("runs").is_array()) throw ShardError(name + ": \"runs\" is not a list");
    } catch (const nlohmann::json::exception& e) {
      throw ShardError(name + ": not a sweep shard file (" + e.what() + ")");
    }
    if (r.spec.n < 1 || r.spec.k < 1 || r.spec.k > r.spec.n)
      throw ShardError(name + ": shard " + std::to_string(r.spec.k) + "/" + std::to_string(r.spec.n) +
                       " is not K/N with 1 <= K <= N");
    r.runs = &j["runs"];
    read.push_back(std::move(r));
  }
  const Read& first = read.front();
  for (const auto& r : read) {
    const std::string d = difference(first.id, r.id);
    if (!d.empty())
      throw ShardError("shards of different studies: " + r.name + " differs from " + first.name + " in " + d);
    if (r.spec.n != first.spec.n)
      throw ShardError("shards of different splits: " + r.name + " is shard " + std::to_string(r.spec.k) + "/" +
                       std::to_string(r.spec.n) + " but " + first.name + " is shard " +
                       std::to_string(first.spec.k) + "/" + std::to_string(first.spec.n));
  }
  const std::size_t n = first.spec.n;
  std::map<std::size_t, const Read*> by_k;
  for (const auto& r : read) {
    const auto [it, fresh] = by_k.emplace(r.spec.k, &r);
    if (!fresh)
      throw ShardError("shard " + std::to_string(r.spec.k) + "/" + std::to_string(n) + " given twice: " +
                       it->second->name + " and " + r.name);
  }
  std::vector<std::size_t> missing;
  for (std::size_t k = 1; k <= n; ++k)
    if (!by_k.count(k)) missing.push_back(k);
  if (!missing.empty())
    throw ShardError("missing shard" + std::string(missing.size() > 1 ? "s " : " ") + join_numbers(missing, n) +
                     " (have " + std::to_string(by_k.size()) + " of " + std::to_string(n) + ")");
  MergedStudy m;
  m.id = first.id;
  const std::size_t total = m.id.total_runs();
  m.summaries.assign(total, nlohmann::json());
  for (const auto& [k, r] : by_k) {
    const auto expected = shard_runs(total, r->spec);
    if (r->runs->size() != expected.size())
      throw ShardError(r->name + ": holds " + std::to_string(r->runs->size()) + " runs, shard " +
                       std::to_string(k) + "/" + std::to_string(n) + " of " + std::to_string(total) +
                       " has " + std::to_string(expected.size()));
    for (std::size_t i = 0; i < expected.size(); ++i) {
      const auto& run = (*r->runs)[i];
      if (!run.is_object() || !run.contains("run") || run["run"] != expected[i] || !run.contains("summary") ||
          !run["summary"].is_object())
        throw ShardError(r->name + ": entry " + std::to_string(i) + " is not run " + std::to_string(expected[i]) +
                         " with its summary");
      m.summaries[expected[i]] = run["summary"];
    }
    m.wall_s += r->wall_s;
  }
  return m;
}

}  // namespace sbnav::sim
