#pragma once
/// @file
/// Monte Carlo over seeds and parameter grids (`sbnav sweep`): runs a mission for many seeds
/// (and grid points) on several threads and summarises the error statistics per grid point,
/// vehicle and estimator. Everything written depends only on the set of per-run results, never
/// on the threads or on how a study was split into shards (shard.hpp).

#include <nlohmann/json.hpp>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "sbnav/sim/grid.hpp"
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

/// What identifies a study: two shards merge only when these are equal.
struct StudyId {
  std::string mission;         ///< the mission's name
  std::string mission_sha256;  ///< of the mission file's text (hex)
  std::vector<GridAxis> grid;  ///< empty: the mission as written
  std::vector<std::uint64_t> seeds;
  std::string code_version;    ///< sbnav::version::full() of the build that ran it
  std::string code_commit;     ///< sbnav::version::commit()
  bool code_dirty = false;     ///< built with uncommitted changes

  std::size_t points() const;  ///< grid points (1 without a grid)
  std::size_t total_runs() const { return points() * seeds.size(); }
  bool operator==(const StudyId& o) const;
};

/// Run `r` of a study is grid point r / seeds.size() with seed seeds[r % seeds.size()]:
/// (grid point, seed) order.
struct RunRef {
  std::size_t point;
  std::uint64_t seed;
};
RunRef run_ref(const StudyId& id, std::size_t run);

/// Called after each finished run with (runs done, runs to do), from the worker threads (never
/// two at once).
using SweepProgress = std::function<void(std::size_t done, std::size_t total)>;

/// Runs the study's `runs` (indices as in run_ref) on `jobs` threads; `missions[p]` is grid
/// point p. Returns one summary per entry of `runs`, in that order, each normalised by a
/// round trip through JSON text (so a summary read back from a shard file is the same value).
std::vector<nlohmann::json> run_study(const StudyId& id, const std::vector<Mission>& missions,
                                      const std::vector<std::size_t>& runs, int jobs,
                                      const SweepProgress& progress = {});

/// Linear-interpolated percentile (0..100) of `v`.
double percentile(std::vector<double> v, double pct);

/// The distribution-free confidence interval of the median from order statistics: the
/// sorted values x(l) and x(n+1-l) with the largest l for which the exact binomial coverage
/// 1 - 2 P(B <= l-1), B ~ Bin(n, 1/2), is at least `level`. With too few values for that
/// (n < 6 at 95 %) it is [min, max] and its coverage (1 - 2^(1-n)) is below `level`.
struct MedianCi {
  double lo = 0.0;
  double hi = 0.0;
  double coverage = 0.0;  ///< exact probability that [lo, hi] holds the true median
  std::size_t lo_rank = 0;  ///< 1-based ranks of lo and hi among the sorted values
  std::size_t hi_rank = 0;
};
MedianCi median_ci(std::vector<double> v, double level = 0.95);

/// The value of sweep.json's "median_ci_method".
inline constexpr const char* kMedianCiMethod = "order statistics, 95 %";

/// sweep.json of a whole study: `summaries` holds every run in run order (run_ref). Per grid
/// point (its assignments) and per vehicle and estimator, the median / p95 / mean / min / max
/// and the median's confidence interval of rms_m, final_m and of each at_s entry; the per-run
/// summaries; without a grid also the one point's statistics as "stats" (the layout of
/// sweeps before grids). Throws std::invalid_argument when `summaries` do not fit `id`.
nlohmann::json study_sweep_json(const StudyId& id, const std::vector<nlohmann::json>& summaries,
                                double wall_s);

/// sweep.json of a sweep without a grid (study_sweep_json with no mission hash or code
/// version).
nlohmann::json sweep_json(const Mission& m, const SweepResult& r);

}  // namespace sbnav::sim
