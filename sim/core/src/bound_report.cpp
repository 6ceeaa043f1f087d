#include "sbnav/sim/bound_report.hpp"

#include <cmath>
#include <fstream>
#include <stdexcept>

#include "sbnav/common/units.hpp"

namespace sbnav::sim {

BoundStats bound_stats(const Series& s, std::int64_t cycle_ns) {
  BoundStats st;
  if (s.bound_trace_m2.size() != s.samples.size()) return st;
  double sum = 0.0, sum_after = 0.0, last = 0.0;
  for (std::size_t i = 0; i < s.samples.size(); ++i) {
    const std::int64_t t = s.samples[i].t_ns;
    if (t % cycle_ns != 0) continue;  // the cycles the errors are measured at
    const double tr = s.bound_trace_m2[i];
    ++st.cycles;
    sum += tr;
    last = tr;
    if (t > kNsPerHour) {
      ++st.cycles_after_1h;
      sum_after += tr;
    }
  }
  if (st.cycles == 0) return st;
  st.rms_m = std::sqrt(sum / static_cast<double>(st.cycles));
  st.final_m = std::sqrt(last);
  if (st.cycles_after_1h > 0) st.rms_after_1h_m = std::sqrt(sum_after / static_cast<double>(st.cycles_after_1h));
  return st;
}

std::optional<double> rms_after_1h_m(const Series& s, std::int64_t cycle_ns) {
  double sum2 = 0.0;
  std::size_t n = 0;
  for (const auto& smp : s.samples) {
    if (smp.t_ns % cycle_ns != 0 || smp.t_ns <= kNsPerHour) continue;
    sum2 += (smp.est_m - smp.truth_m).squaredNorm();
    ++n;
  }
  if (n == 0) return std::nullopt;
  return std::sqrt(sum2 / static_cast<double>(n));
}

void append_bound_fields(nlohmann::json& e, const Series& s, std::int64_t cycle_ns) {
  const auto after = rms_after_1h_m(s, cycle_ns);
  e["rms_after_1h_m"] = after ? nlohmann::json(*after) : nlohmann::json(nullptr);
  const BoundStats b = bound_stats(s, cycle_ns);
  const bool has = b.cycles > 0;
  e["bound_rms_m"] = has ? nlohmann::json(b.rms_m) : nlohmann::json(nullptr);
  e["bound_final_m"] = has ? nlohmann::json(b.final_m) : nlohmann::json(nullptr);
  e["bound_rms_after_1h_m"] = has && b.cycles_after_1h > 0 ? nlohmann::json(b.rms_after_1h_m) : nlohmann::json(nullptr);
}

nlohmann::json bound_json(const Mission& m, const MissionResult& r, std::size_t max_points) {
  nlohmann::json j;
  j["mission"] = m.name;
  j["seed"] = r.seed;
  j["sim_duration_s"] = ns_to_s(r.duration_ns);
  j["world_mode"] = m.world_mode == WorldMode::kShared ? "shared" : "per_estimator";
  j["bound"] = "posterior Cramer-Rao bound (Tichavsky et al. 1998), covariance form, along each world's truth; "
               "rms_m = sqrt(mean trace of the position block) over the ranging cycles";
  nlohmann::json vehicles = nlohmann::json::object();
  for (const auto& s : r.series) {
    const BoundStats b = bound_stats(s, m.acoustic.cycle_ns);
    if (b.cycles == 0) continue;
    nlohmann::json e;
    e["world"] = s.world;
    e["states"] = s.bound_states;
    e["cycles"] = b.cycles;
    e["rms_m"] = b.rms_m;
    e["final_m"] = b.final_m;
    e["rms_after_1h_m"] = b.cycles_after_1h > 0 ? nlohmann::json(b.rms_after_1h_m) : nlohmann::json(nullptr);
    const std::size_t every = max_points > 0 ? (b.cycles + max_points - 1) / max_points : 1;
    nlohmann::json t = nlohmann::json::array(), v = nlohmann::json::array();
    std::size_t k = 0;
    for (std::size_t i = 0; i < s.samples.size(); ++i) {
      if (s.samples[i].t_ns % m.acoustic.cycle_ns != 0) continue;
      if (k++ % every != 0 && k != b.cycles) continue;  // every k-th, and always the last
      t.push_back(ns_to_s(s.samples[i].t_ns));
      v.push_back(std::sqrt(s.bound_trace_m2[i]));
    }
    e["series"] = {{"every", every}, {"t_s", t}, {"sqrt_trace_m", v}};
    vehicles[s.vehicle][s.estimator] = e;
  }
  j["vehicles"] = vehicles;
  return j;
}

void write_bound_json(const Mission& m, const MissionResult& r, const std::string& path) {
  std::ofstream out(path);
  out << bound_json(m, r).dump(2) << "\n";
  out.close();
  if (!out) throw std::runtime_error("cannot write " + path);
}

}  // namespace sbnav::sim
