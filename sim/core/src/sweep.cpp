#include "sbnav/sim/sweep.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <map>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "sbnav/sim/report.hpp"
#include "sbnav/sim/simulator.hpp"

namespace sbnav::sim {

std::size_t StudyId::points() const {
  std::size_t n = 1;
  for (const auto& a : grid) n *= a.values.size();
  return n;
}

bool StudyId::operator==(const StudyId& o) const {
  auto same_grid = [&] {
    if (grid.size() != o.grid.size()) return false;
    for (std::size_t i = 0; i < grid.size(); ++i)
      if (grid[i].key != o.grid[i].key || grid[i].values != o.grid[i].values) return false;
    return true;
  };
  return mission == o.mission && mission_sha256 == o.mission_sha256 && same_grid() &&
         seeds == o.seeds && code_version == o.code_version && code_commit == o.code_commit &&
         code_dirty == o.code_dirty;
}

RunRef run_ref(const StudyId& id, std::size_t run) {
  if (id.seeds.empty() || run >= id.total_runs()) throw std::out_of_range("run index out of range");
  return {run / id.seeds.size(), id.seeds[run % id.seeds.size()]};
}

std::vector<nlohmann::json> run_study(const StudyId& id, const std::vector<Mission>& missions,
                                      const std::vector<std::size_t>& runs, int jobs,
                                      const SweepProgress& progress) {
  if (missions.size() != id.points())
    throw std::invalid_argument("run_study: " + std::to_string(missions.size()) + " missions for " +
                                std::to_string(id.points()) + " grid points");
  std::vector<nlohmann::json> out(runs.size());
  std::atomic<std::size_t> next{0};
  std::size_t done = 0;
  std::exception_ptr error;
  std::mutex mutex;
  auto worker = [&] {
    for (;;) {
      const std::size_t i = next.fetch_add(1);
      if (i >= runs.size()) return;
      try {
        const RunRef ref = run_ref(id, runs[i]);
        const Mission& m = missions[ref.point];
        const MissionResult res = run_mission(m, ref.seed);
        // What a shard file gives back: NaN becomes null, every number its shortest text.
        out[i] = nlohmann::json::parse(summary_json(m, res, false).dump());
        std::lock_guard<std::mutex> lock(mutex);
        ++done;
        if (progress) progress(done, runs.size());
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        if (!error) error = std::current_exception();
      }
    }
  };
  const int n = std::max(1, std::min<int>(jobs, static_cast<int>(runs.size())));
  std::vector<std::thread> threads;
  for (int i = 0; i < n; ++i) threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  if (error) std::rethrow_exception(error);
  return out;
}

SweepResult run_sweep(const Mission& m, const std::vector<std::uint64_t>& seeds, int jobs) {
  const auto t0 = std::chrono::steady_clock::now();
  StudyId id;
  id.mission = m.name;
  id.seeds = seeds;
  std::vector<std::size_t> runs(seeds.size());
  for (std::size_t i = 0; i < runs.size(); ++i) runs[i] = i;
  SweepResult r;
  r.seeds = seeds;
  r.summaries = run_study(id, {m}, runs, jobs);
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

double percentile(std::vector<double> v, double pct) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double pos = pct / 100.0 * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  const double f = pos - static_cast<double>(lo);
  return v[lo] + f * (v[hi] - v[lo]);
}

MedianCi median_ci(std::vector<double> v, double level) {
  MedianCi ci;
  const std::size_t n = v.size();
  if (n == 0) {
    ci.lo = ci.hi = std::nan("");
    return ci;
  }
  std::sort(v.begin(), v.end());
  // P(B <= i) for B ~ Bin(n, 1/2), term by term in logs: log C(n, i) 2^-n.
  const double tail = (1.0 - level) / 2.0;
  double log_pmf = -static_cast<double>(n) * std::log(2.0);
  double cdf = 0.0;
  std::size_t l = 0;  // the largest l with P(B <= l-1) <= tail, 0 when none
  double cdf_below_l = 0.0;
  for (std::size_t i = 0; i < n / 2; ++i) {
    cdf += std::exp(log_pmf);
    if (cdf > tail) break;
    l = i + 1;
    cdf_below_l = cdf;
    log_pmf += std::log(static_cast<double>(n - i)) - std::log(static_cast<double>(i + 1));
  }
  if (l == 0) {
    l = 1;
    cdf_below_l = std::exp(-static_cast<double>(n) * std::log(2.0));  // P(B <= 0)
  }
  ci.lo_rank = l;
  ci.hi_rank = n + 1 - l;
  ci.lo = v[ci.lo_rank - 1];
  ci.hi = v[ci.hi_rank - 1];
  ci.coverage = std::max(0.0, 1.0 - 2.0 * cdf_below_l);
  return ci;
}

namespace {

nlohmann::json describe(const std::vector<double>& v) {
  double sum = 0.0;
  for (double x : v) sum += x;
  const MedianCi ci = median_ci(v);
  return {{"median", percentile(v, 50.0)},
          {"p95", percentile(v, 95.0)},
          {"mean", v.empty() ? 0.0 : sum / static_cast<double>(v.size())},
          {"min", *std::min_element(v.begin(), v.end())},
          {"max", *std::max_element(v.begin(), v.end())},
          {"median_ci", {{"lo", ci.lo}, {"hi", ci.hi}, {"coverage", ci.coverage},
                         {"ranks", {ci.lo_rank, ci.hi_rank}}}}};
}

using Summaries = std::vector<const nlohmann::json*>;

/// The bound's fields and the error after the first hour (bound_report.hpp), where every seed
/// has them.
void add_bound_stats(nlohmann::json& x, const Summaries& summaries, const std::string& vehicle,
                     const std::string& est) {
  for (const char* key : {"rms_after_1h_m", "bound_rms_m", "bound_final_m", "bound_rms_after_1h_m"}) {
    std::vector<double> v;
    for (const auto* s : summaries) {
      const auto& e = s->at("vehicles").at(vehicle).at(est);
      if (!e.contains(key) || !e[key].is_number()) break;
      v.push_back(e[key].get<double>());
    }
    if (!v.empty() && v.size() == summaries.size()) x[key] = describe(v);
  }
}

/// Per vehicle and estimator, the statistics over `summaries` (one grid point's seeds).
nlohmann::json point_stats(const Summaries& summaries) {
  nlohmann::json stats = nlohmann::json::object();
  if (summaries.empty()) return stats;
  // at(): a summary read from a shard file may lack what the first one has (a type_error or
  // out_of_range, never undefined behaviour).
  for (const auto& [vehicle, ests] : summaries.front()->at("vehicles").items()) {
    for (const auto& [est, first] : ests.items()) {
      std::vector<double> rms, fin;
      std::map<std::string, std::vector<double>> at;
      for (const auto* s : summaries) {
        const auto& e = s->at("vehicles").at(vehicle).at(est);
        rms.push_back(e.at("rms_m").get<double>());
        fin.push_back(e.at("final_m").get<double>());
        for (const auto& [k, v] : e.at("at_s").items()) at[k].push_back(v.get<double>());
      }
      nlohmann::json x;
      x["rms_m"] = describe(rms);
      x["final_m"] = describe(fin);
      nlohmann::json atj = nlohmann::json::object();
      for (const auto& [k, v] : at) atj[k] = describe(v);
      x["at_s"] = atj;
      add_bound_stats(x, summaries, vehicle, est);
      stats[vehicle][est] = x;
    }
  }
  return stats;
}

}  // namespace

nlohmann::json study_sweep_json(const StudyId& id, const std::vector<nlohmann::json>& summaries,
                                double wall_s) {
  if (summaries.size() != id.total_runs())
    throw std::invalid_argument("sweep: " + std::to_string(summaries.size()) + " summaries for " +
                                std::to_string(id.total_runs()) + " runs");
  nlohmann::json j;
  j["mission"] = id.mission;
  j["runs"] = id.seeds.size();
  j["seeds"] = id.seeds;
  j["wall_s"] = wall_s;
  j["median_ci_method"] = kMedianCiMethod;
  j["study"] = {{"mission_sha256", id.mission_sha256},
                {"code_version", id.code_version},
                {"code_commit", id.code_commit},
                {"code_dirty", id.code_dirty},
                {"total_runs", id.total_runs()}};
  nlohmann::json grid = nlohmann::json::array();
  for (const auto& a : id.grid) grid.push_back({{"key", a.key}, {"values", a.values}});
  j["grid"] = grid;
  nlohmann::json per_seed = nlohmann::json::array();
  nlohmann::json points = nlohmann::json::array();
  const auto assignments = grid_points(id.grid);
  const std::size_t seeds = id.seeds.size();
  for (std::size_t p = 0; p < assignments.size(); ++p) {
    Summaries mine;
    for (std::size_t s = 0; s < seeds; ++s) {
      const nlohmann::json& summary = summaries[p * seeds + s];
      mine.push_back(&summary);
      nlohmann::json entry = summary;
      if (!id.grid.empty()) entry["point"] = p;
      per_seed.push_back(std::move(entry));
    }
    nlohmann::json set = nlohmann::json::object();
    for (const auto& [k, v] : assignments[p]) set[k] = v;
    nlohmann::json point;
    point["index"] = p;
    point["assignments"] = set;
    point["stats"] = point_stats(mine);
    if (id.grid.empty()) j["stats"] = point["stats"];
    points.push_back(std::move(point));
  }
  j["points"] = points;
  j["per_seed"] = per_seed;
  return j;
}

nlohmann::json sweep_json(const Mission& m, const SweepResult& r) {
  StudyId id;
  id.mission = m.name;
  id.seeds = r.seeds;
  return study_sweep_json(id, r.summaries, r.wall_s);
}

}  // namespace sbnav::sim
