#pragma once
/// @file
/// The posterior bound in the reports: its statistics per series (over the same ranging
/// cycles as the errors), the fields summary.json gains, and bound.json (`sbnav bound`, and
/// the bag's `sbnav_bound` metadata of `sbnav run`).
///
/// The bound's RMS is the square root of the mean trace of its position block over the cycles;
/// "after the first hour" takes the cycles after 1 h of mission time only, because in the first
/// hour a filter can look better than the bound, which averages over the filter's prior on the
/// biases (issue 17).

#include <nlohmann/json.hpp>
#include <cstdint>
#include <optional>
#include <string>

#include "sbnav/sim/simulator.hpp"

namespace sbnav::sim {

struct BoundStats {
  std::size_t cycles = 0;          ///< ranging cycles with a bound (0: no bound)
  std::size_t cycles_after_1h = 0;
  double rms_m = 0.0;              ///< sqrt(mean trace), over every cycle
  double final_m = 0.0;            ///< sqrt(trace) at the last cycle
  double rms_after_1h_m = 0.0;     ///< over the cycles after the first hour
};

BoundStats bound_stats(const Series& s, std::int64_t cycle_ns);

/// RMS of the estimate's horizontal error over the cycles after the first hour; nullopt when
/// the mission has none.
std::optional<double> rms_after_1h_m(const Series& s, std::int64_t cycle_ns);

/// Adds rms_after_1h_m, bound_rms_m, bound_final_m and bound_rms_after_1h_m to a series'
/// summary.json entry (null when there is no value: no bound, or a mission of at most 1 h).
void append_bound_fields(nlohmann::json& entry, const Series& s, std::int64_t cycle_ns);

/// bound.json: per vehicle and estimator with a model, its world, states, statistics and the
/// series (mission time, sqrt trace) at every cycle, every k-th beyond `max_points`.
nlohmann::json bound_json(const Mission& m, const MissionResult& r, std::size_t max_points = 5000);

/// Writes bound_json to `path`. Throws on I/O errors.
void write_bound_json(const Mission& m, const MissionResult& r, const std::string& path);

}  // namespace sbnav::sim
