#pragma once
/// @file
/// Error statistics of a run and the files `sbnav sim` writes: summary.json (the contract other
/// tools read) and estimates.csv.

#include <nlohmann/json.hpp>
#include <map>
#include <string>
#include <vector>

#include "sbnav/sim/simulator.hpp"

namespace sbnav::sim {

/// Horizontal error statistics of one series, sampled at every ranging cycle.
struct ErrorStats {
  double rms_m = 0.0;
  double max_m = 0.0;
  double final_m = 0.0;
  double final_dx_m = 0.0;  ///< estimate - truth, north
  double final_dy_m = 0.0;  ///< estimate - truth, east
  std::map<long long, double> at_s;  ///< error at each full hour of mission time
  std::size_t samples = 0;
  /// Fraction of samples whose error lies inside the filter's own 95 % ellipse.
  double inside_95_fraction = 0.0;
  /// First instant from which the error stays below 10 m to the end (s); < 0 if never.
  double settled_10m_s = -1.0;
};

ErrorStats error_stats(const Series& s, std::int64_t cycle_ns);

/// summary.json as a JSON value (without wall_s when `with_wall` is false).
nlohmann::json summary_json(const Mission& m, const MissionResult& r, bool with_wall = true);

/// Writes DIR/summary.json and DIR/estimates.csv (creating DIR). Throws on I/O errors.
void write_outputs(const Mission& m, const MissionResult& r, const std::string& dir);

/// Human-readable table of the result.
std::string result_table(const Mission& m, const MissionResult& r);

/// Shortest decimal text that reads back as the same double.
std::string exact_number(double v);

}  // namespace sbnav::sim
