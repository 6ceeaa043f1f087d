#include "sbnav/sim/sweep.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <mutex>
#include <thread>

#include "sbnav/sim/report.hpp"
#include "sbnav/sim/simulator.hpp"

namespace sbnav::sim {

SweepResult run_sweep(const Mission& m, const std::vector<std::uint64_t>& seeds, int jobs) {
  const auto t0 = std::chrono::steady_clock::now();
  SweepResult r;
  r.seeds = seeds;
  r.summaries.resize(seeds.size());
  std::atomic<std::size_t> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto worker = [&] {
    for (;;) {
      const std::size_t i = next.fetch_add(1);
      if (i >= seeds.size()) return;
      try {
        const MissionResult res = run_mission(m, seeds[i]);
        r.summaries[i] = summary_json(m, res, false);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
      }
    }
  };
  const int n = std::max(1, std::min<int>(jobs, static_cast<int>(seeds.size())));
  std::vector<std::thread> threads;
  for (int i = 0; i < n; ++i) threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  if (error) std::rethrow_exception(error);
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

namespace {
nlohmann::json describe(const std::vector<double>& v) {
  double sum = 0.0;
  for (double x : v) sum += x;
  return {{"median", percentile(v, 50.0)},
          {"p95", percentile(v, 95.0)},
          {"mean", v.empty() ? 0.0 : sum / static_cast<double>(v.size())},
          {"min", *std::min_element(v.begin(), v.end())},
          {"max", *std::max_element(v.begin(), v.end())}};
}
/// The bound's fields and the error after the first hour (bound_report.hpp), where every seed
/// has them.
void add_bound_stats(nlohmann::json& x, const std::vector<nlohmann::json>& summaries,
                     const std::string& vehicle, const std::string& est) {
  for (const char* key : {"rms_after_1h_m", "bound_rms_m", "bound_final_m", "bound_rms_after_1h_m"}) {
    std::vector<double> v;
    for (const auto& s : summaries) {
      const auto& e = s["vehicles"][vehicle][est];
      if (!e.contains(key) || !e[key].is_number()) break;
      v.push_back(e[key].get<double>());
    }
    if (!v.empty() && v.size() == summaries.size()) x[key] = describe(v);
  }
}
}  // namespace

nlohmann::json sweep_json(const Mission& m, const SweepResult& r) {
  nlohmann::json j;
  j["mission"] = m.name;
  j["runs"] = r.seeds.size();
  j["seeds"] = r.seeds;
  j["wall_s"] = r.wall_s;
  j["per_seed"] = r.summaries;
  nlohmann::json stats = nlohmann::json::object();
  if (!r.summaries.empty()) {
    for (const auto& [vehicle, ests] : r.summaries.front()["vehicles"].items()) {
      for (const auto& [est, first] : ests.items()) {
        std::vector<double> rms, fin;
        std::map<std::string, std::vector<double>> at;
        for (const auto& s : r.summaries) {
          const auto& e = s["vehicles"][vehicle][est];
          rms.push_back(e["rms_m"].get<double>());
          fin.push_back(e["final_m"].get<double>());
          for (const auto& [k, v] : e["at_s"].items()) at[k].push_back(v.get<double>());
        }
        nlohmann::json x;
        x["rms_m"] = describe(rms);
        x["final_m"] = describe(fin);
        nlohmann::json atj = nlohmann::json::object();
        for (const auto& [k, v] : at) atj[k] = describe(v);
        x["at_s"] = atj;
        add_bound_stats(x, r.summaries, vehicle, est);
        stats[vehicle][est] = x;
      }
    }
  }
  j["stats"] = stats;
  return j;
}

}  // namespace sbnav::sim
