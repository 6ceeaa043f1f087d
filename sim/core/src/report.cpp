#include "sbnav/sim/report.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "sbnav/common/units.hpp"
#include "sbnav/sim/bound_report.hpp"

namespace sbnav::sim {
namespace {
constexpr double kChi2_2dof_95 = 5.991464547107979;
}  // namespace

std::string exact_number(double v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

ErrorStats error_stats(const Series& s, std::int64_t cycle_ns) {
  ErrorStats st;
  double sum2 = 0.0;
  std::size_t inside = 0;
  for (const auto& smp : s.samples) {
    const Eigen::Vector2d e = smp.est_m - smp.truth_m;
    const double err = e.norm();
    if (smp.t_ns % kNsPerHour == 0) st.at_s[smp.t_ns / kNsPerS] = err;
    if (smp.t_ns % cycle_ns != 0) continue;  // statistics over ranging cycles only
    ++st.samples;
    sum2 += err * err;
    st.max_m = std::max(st.max_m, err);
    const Eigen::Matrix2d p = smp.p_m2;
    if (p.determinant() > 0.0 && e.dot(p.inverse() * e) <= kChi2_2dof_95) ++inside;
  }
  for (auto it = s.samples.rbegin(); it != s.samples.rend(); ++it) {
    if ((it->est_m - it->truth_m).norm() >= 10.0) break;
    st.settled_10m_s = ns_to_s(it->t_ns);
  }
  if (!s.samples.empty()) {
    const auto& last = s.samples.back();
    const Eigen::Vector2d e = last.est_m - last.truth_m;
    st.final_m = e.norm();
    st.final_dx_m = e.x();
    st.final_dy_m = e.y();
  }
  if (st.samples > 0) {
    st.rms_m = std::sqrt(sum2 / static_cast<double>(st.samples));
    st.inside_95_fraction = static_cast<double>(inside) / static_cast<double>(st.samples);
  }
  return st;
}

nlohmann::json extra_states_json(const Series& s) {
  if (s.samples.empty() || s.samples.back().extra.empty()) return nullptr;
  const Sample& last = s.samples.back();
  nlohmann::json out = nlohmann::json::object();
  for (std::size_t i = 0; i < last.extra.size(); ++i) {
    const estimator::ExtraState& x = last.extra[i];
    const double truth = i < last.extra_truth.size() ? last.extra_truth[i] : std::nan("");
    auto number = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
    nlohmann::json e;
    e["final"] = number(x.value);
    e["final_sigma"] = number(x.sigma);
    e["truth_final"] = number(truth);
    if (std::isfinite(truth) && std::isfinite(x.value) && std::isfinite(x.sigma))
      e["within_3sigma"] = std::fabs(x.value - truth) <= 3.0 * x.sigma;
    else
      e["within_3sigma"] = nullptr;
    out[x.name] = e;
  }
  return out;
}

std::vector<std::string> extra_state_columns(const MissionResult& r) {
  std::vector<std::string> names;
  for (const auto& s : r.series)
    for (const auto& smp : s.samples)
      for (const auto& x : smp.extra)
        if (std::find(names.begin(), names.end(), x.name) == names.end()) names.push_back(x.name);
  return names;
}

namespace {
/// The extra columns of one estimates.csv row (see extra_state_columns), each with its comma.
void append_extra_cells(const Sample& smp, const std::vector<std::string>& names, std::string& line) {
  for (const auto& name : names) {
    std::size_t i = 0;
    while (i < smp.extra.size() && smp.extra[i].name != name) ++i;
    if (i == smp.extra.size()) {
      line += ",,,";
      continue;
    }
    const double truth = i < smp.extra_truth.size() ? smp.extra_truth[i] : std::nan("");
    line += ',' + exact_number(smp.extra[i].value) + ',' + exact_number(smp.extra[i].sigma) + ',';
    if (!std::isnan(truth)) line += exact_number(truth);
  }
}
}  // namespace

nlohmann::json summary_json(const Mission& m, const MissionResult& r, bool with_wall) {
  nlohmann::json j;
  j["mission"] = m.name;
  j["seed"] = r.seed;
  j["sim_duration_s"] = ns_to_s(r.duration_ns);
  if (with_wall) j["wall_s"] = r.wall_s;
  j["world_mode"] = m.world_mode == WorldMode::kShared ? "shared" : "per_estimator";
  nlohmann::json vehicles = nlohmann::json::object();
  for (const auto& s : r.series) {
    const ErrorStats st = error_stats(s, m.acoustic.cycle_ns);
    nlohmann::json e;
    e["rms_m"] = st.rms_m;
    e["max_m"] = st.max_m;
    e["final_m"] = st.final_m;
    e["final_dx_m"] = st.final_dx_m;
    e["final_dy_m"] = st.final_dy_m;
    nlohmann::json at = nlohmann::json::object();
    for (const auto& [t, v] : st.at_s) at[std::to_string(t)] = v;
    e["at_s"] = at;
    e["samples"] = st.samples;
    e["inside_95_fraction"] = st.inside_95_fraction;
    if (st.settled_10m_s >= 0.0)
      e["settled_10m_s"] = st.settled_10m_s;
    else
      e["settled_10m_s"] = nullptr;
    e["world"] = s.world;
    if (nlohmann::json x = extra_states_json(s); !x.is_null()) e["extra_states"] = x;
    append_bound_fields(e, s, m.acoustic.cycle_ns);
    vehicles[s.vehicle][s.estimator] = e;
  }
  j["vehicles"] = vehicles;
  nlohmann::json worlds = nlohmann::json::array();
  for (const auto& w : r.reports) {
    nlohmann::json x;
    x["world"] = w.world;
    x["vehicle"] = w.vehicle;
    x["acoustic"] = {{"pings", w.acoustic.pings},
                     {"delivered", w.acoustic.delivered},
                     {"lost", w.acoustic.lost},
                     {"false_responses", w.acoustic.false_responses},
                     {"multipath", w.acoustic.multipath},
                     {"blackout", w.acoustic.blackout},
                     {"out_of_range", w.acoustic.out_of_range}};
    nlohmann::json est;
    est["ranges_in"] = w.bank.ranges_in;
    est["ranges_late"] = w.bank.ranges_late;
    est["ranges_invalid"] = w.bank.ranges_invalid;
    est["dr_rejected"] = w.bank.dr_rejected;
    est["pf_resamples"] = w.bank.pf_resamples;
    est["accepted"] = w.bank.accepted;
    est["rejected"] = w.bank.rejected;
    x["estimator"] = est;
    worlds.push_back(x);
  }
  j["worlds"] = worlds;
  return j;
}

void write_outputs(const Mission& m, const MissionResult& r, const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create output folder " + dir + ": " + ec.message());
  {
    const std::string path = dir + "/summary.json";
    std::ofstream out(path);
    out << summary_json(m, r).dump(2) << "\n";
    out.close();
    if (!out) throw std::runtime_error("cannot write " + path);
  }
  const std::string path = dir + "/estimates.csv";
  std::ofstream out(path);
  const std::vector<std::string> extra_names = extra_state_columns(r);
  out << "t_s,vehicle,estimator,world,x_m,y_m,true_x_m,true_y_m,err_m,err_x_m,err_y_m,"
         "pxx_m2,pxy_m2,pyy_m2,n_eff";
  for (const auto& n : extra_names) out << ',' << n << ',' << n << "_sigma,true_" << n;
  out << '\n';
  std::string line;
  for (const auto& s : r.series) {
    for (const auto& smp : s.samples) {
      const Eigen::Vector2d e = smp.est_m - smp.truth_m;
      line.clear();
      line += exact_number(ns_to_s(smp.t_ns));
      line += ',' + s.vehicle + ',' + s.estimator + ',' + s.world;
      for (double v : {smp.est_m.x(), smp.est_m.y(), smp.truth_m.x(), smp.truth_m.y(), e.norm(),
                       e.x(), e.y(), smp.p_m2(0, 0), smp.p_m2(0, 1), smp.p_m2(1, 1), smp.n_eff}) {
        line += ',';
        line += exact_number(v);
      }
      append_extra_cells(smp, extra_names, line);
      line += '\n';
      out << line;
    }
  }
  out.close();
  if (!out) throw std::runtime_error("cannot write " + path);
}

std::string result_table(const Mission& m, const MissionResult& r) {
  std::ostringstream os;
  char buf[256];
  std::snprintf(buf, sizeof buf, "mission %s  seed %llu  %.1f h simulated in %.3f s\n",
                m.name.c_str(), static_cast<unsigned long long>(r.seed),
                ns_to_s(r.duration_ns) / 3600.0, r.wall_s);
  os << buf;
  // bound_m: the RMS of the posterior bound of the estimator's model over the same cycles;
  // x_bnd: the estimator's RMS over the bound's after the first hour, how the filters are
  // judged (bound_report.hpp). "-" without a model (dr) or without cycles after 1 h.
  std::snprintf(buf, sizeof buf, "%-10s %-11s %9s %9s %9s %9s %9s %8s %9s %6s\n", "vehicle", "est",
                "rms_m", "max_m", "final_m", "final_dx", "final_dy", "in95", "bound_m", "x_bnd");
  os << buf;
  bool any_bound = false;
  for (const auto& s : r.series) {
    const ErrorStats st = error_stats(s, m.acoustic.cycle_ns);
    const BoundStats b = bound_stats(s, m.acoustic.cycle_ns);
    const std::optional<double> after = rms_after_1h_m(s, m.acoustic.cycle_ns);
    char bound[32] = "-", ratio[32] = "-";
    if (b.cycles > 0) {
      any_bound = true;
      std::snprintf(bound, sizeof bound, "%.2f", b.rms_m);
      if (after && b.cycles_after_1h > 0 && b.rms_after_1h_m > 0.0)
        std::snprintf(ratio, sizeof ratio, "%.2f", *after / b.rms_after_1h_m);
    }
    std::snprintf(buf, sizeof buf, "%-10s %-11s %9.2f %9.2f %9.2f %9.2f %9.2f %7.0f%% %9s %6s\n",
                  s.vehicle.c_str(), s.estimator.c_str(), st.rms_m, st.max_m, st.final_m,
                  st.final_dx_m, st.final_dy_m, 100.0 * st.inside_95_fraction, bound, ratio);
    os << buf;
  }
  if (any_bound)
    os << "bound_m: RMS of the posterior bound of the estimator's model; x_bnd: rms / bound after the first hour\n";
  return os.str();
}

}  // namespace sbnav::sim
