#pragma once
/// @file
/// Monte Carlo over seeds (`sbnav sweep`): runs a mission for many seeds on several threads
/// and summarises the error statistics per vehicle and estimator.

#include <nlohmann/json.hpp>
#include <cstdint>
#include <vector>

#include "sbnav/sim/mission.hpp"

namespace sbnav::sim {

struct SweepResult {
  std::vector<std::uint64_t> seeds;
  std::vector<nlohmann::json> summaries;  ///< one summary.json (without wall_s) per seed
  double wall_s = 0.0;
};

/// Runs `m` for every seed in `seeds` on `jobs` threads. Results are in seed order and do not
/// depend on `jobs`.
SweepResult run_sweep(const Mission& m, const std::vector<std::uint64_t>& seeds, int jobs);

/// Linear-interpolated percentile (0..100) of `v`.
double percentile(std::vector<double> v, double pct);

/// sweep.json: per-seed summaries and, per vehicle and estimator, the median / p95 / mean /
/// min / max of rms_m, final_m and of each at_s entry.
nlohmann::json sweep_json(const Mission& m, const SweepResult& r);

}  // namespace sbnav::sim
