#include "nav_message.hpp"

#include <cmath>
#include <stdexcept>

namespace sbnav::estimator {
namespace {

// JSON has no NaN: a state not known (NaN) is stored as null and read back as NaN.
nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }
double number_from(const nlohmann::json& j) { return j.is_null() ? std::nan("") : j.get<double>(); }

}  // namespace

std::string extra_states_problem(const std::vector<estimator::ExtraState>& extra) {
  if (extra.size() > kMaxExtraStates)
    return std::to_string(extra.size()) + " extra states, NavEstimate carries at most " + std::to_string(kMaxExtraStates);
  for (const auto& x : extra)
    if (x.name.empty() || x.name.size() > kMaxExtraNameChars)
      return "extra state name '" + x.name + "' empty or longer than " + std::to_string(kMaxExtraNameChars) + " characters";
  return "";
}

msg::NavEstimate to_msg(const estimator::Estimate& e) {
  msg::NavEstimate m;
  m.stamp_ns(e.stamp_ns);
  m.estimator(e.estimator);
  m.x_m(e.x_m.x());
  m.y_m(e.x_m.y());
  m.lat_deg(std::nan(""));
  m.lon_deg(std::nan(""));
  m.cov_xx_m2(e.p_m2(0, 0));
  m.cov_xy_m2(e.p_m2(0, 1));
  m.cov_yy_m2(e.p_m2(1, 1));
  m.n_eff(e.n_eff);
  m.initialised(e.initialised);
  m.depth_m(e.depth_m);
  // Counters as of the estimate's instant (not of its publication): output depends on inputs only.
  m.ranges_accepted(static_cast<std::uint32_t>(e.ranges_accepted));
  m.ranges_rejected(static_cast<std::uint32_t>(e.ranges_rejected));
  m.last_range_stamp_ns(e.last_range_stamp_ns);
  m.last_range_accepted(e.last_range_accepted);
  m.last_range_reason(e.last_range_reason);
  m.last_range_innovation_m(e.last_range_innovation_m);
  m.last_range_nis(e.last_range_nis);
  if (extra_states_problem(e.extra).empty()) {
    std::vector<msg::ExtraState> xs(e.extra.size());
    for (std::size_t i = 0; i < e.extra.size(); ++i) {
      xs[i].name(e.extra[i].name);
      xs[i].value(e.extra[i].value);
      xs[i].sigma(e.extra[i].sigma);
    }
    m.extra(std::move(xs));
  }
  return m;
}

nlohmann::json checkpoint_json(const std::map<std::string, msg::NavEstimate>& last, const estimator::DrSample& dr) {
  nlohmann::json j;
  j["stamp_ns"] = last.begin()->second.stamp_ns();
  j["speed_mps"] = dr.speed_mps;
  j["heading_rad"] = dr.heading_rad;
  for (const auto& [name, m] : last) {
    nlohmann::json e = {{"x_m", m.x_m()},
                        {"y_m", m.y_m()},
                        {"cov_m2", {m.cov_xx_m2(), m.cov_xy_m2(), m.cov_yy_m2()}},
                        {"initialised", m.initialised()}};
    if (!m.extra().empty()) {
      nlohmann::json xs = nlohmann::json::array();
      for (const auto& x : m.extra())
        xs.push_back({{"name", x.name().to_string()}, {"value", number_or_null(x.value())}, {"sigma", number_or_null(x.sigma())}});
      e["extra"] = xs;
    }
    j["estimators"][name] = e;
  }
  return j;
}

estimator::ResumeState resume_from(const nlohmann::json& j) {
  estimator::ResumeState r;
  try {
    r.stamp_ns = j.at("stamp_ns").get<std::int64_t>();
    r.speed_mps = j.at("speed_mps").get<double>();
    r.heading_rad = j.at("heading_rad").get<double>();
    for (const auto& [name, e] : j.at("estimators").items()) {
      estimator::ResumeState::Entry x;
      x.x_m = {e.at("x_m").get<double>(), e.at("y_m").get<double>()};
      const auto& c = e.at("cov_m2");
      x.p_m2 << c.at(0).get<double>(), c.at(1).get<double>(), c.at(1).get<double>(), c.at(2).get<double>();
      x.initialised = e.at("initialised").get<bool>();
      if (!x.x_m.allFinite() || !x.p_m2.allFinite()) throw std::runtime_error(name + ": not finite");
      if (e.contains("extra")) {
        for (const auto& s : e.at("extra"))
          x.extra.push_back({s.at("name").get<std::string>(), number_from(s.at("value")), number_from(s.at("sigma"))});
        const std::string why = extra_states_problem(x.extra);
        if (!why.empty()) throw std::runtime_error(name + ": " + why);
      }
      r.estimators[name] = x;
    }
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(e.what());
  }
  if (!std::isfinite(r.speed_mps) || !std::isfinite(r.heading_rad) || r.estimators.empty())
    throw std::runtime_error("no usable estimate in it");
  return r;
}

}  // namespace sbnav::estimator
