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

/// summary.json's per-estimator "extra_states" of a series with extra states (null without):
/// for each state, at the last sample, `final` (the estimate), `final_sigma`, `truth_final`
/// (null when the simulator does not know the state) and `within_3sigma` (|final - truth| <=
/// 3 final_sigma; null without a truth or with a non-finite estimate or sigma).
nlohmann::json extra_states_json(const Series& s);

/// The extra state names of estimates.csv: every name any series of `r` reports, in the order
/// they first appear (series in report order, states in each estimator's order). Each adds
/// the columns `<name>,<name>_sigma,true_<name>` after the fixed ones, empty where a series
/// does not carry that state (and the truth empty where it is not known). None for the
/// paper's filters, whose file is then as before.
std::vector<std::string> extra_state_columns(const MissionResult& r);

/// Human-readable table of the result.
std::string result_table(const Mission& m, const MissionResult& r);

/// Shortest decimal text that reads back as the same double.
std::string exact_number(double v);

}  // namespace sbnav::sim
