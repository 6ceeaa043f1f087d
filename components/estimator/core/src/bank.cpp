#include "sbnav/estimator/bank.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "sbnav/estimator/registry.hpp"

namespace sbnav::estimator {
namespace {
bool same_model(const DrErrorModel& a, const DrErrorModel& b) {
  return a.speed_sigma_mps == b.speed_sigma_mps && a.speed_bias_sigma_mps == b.speed_bias_sigma_mps &&
         a.heading_sigma_rad == b.heading_sigma_rad &&
         a.heading_bias_sigma_rad == b.heading_bias_sigma_rad &&
         a.random_walk_m2ps == b.random_walk_m2ps;
}
}  // namespace

EstimatorBank::EstimatorBank(BankConfig cfg) {
  const Prior prior{cfg.initial_m, cfg.initial_sigma_m};
  for (auto& c : cfg.estimators) {
    if (std::find(names_.begin(), names_.end(), c.name) != names_.end())
      throw std::invalid_argument("EstimatorBank: two estimators named '" + c.name + "'");
    Slot s;
    // Estimators with the same DR model share one dead reckoner (the sums are the same).
    while (s.dr < drs_.size() && !same_model(drs_[s.dr].model(), c.dr_model)) ++s.dr;
    if (s.dr == drs_.size()) drs_.emplace_back(c.dr_model);
    s.estimator = make_estimator(c, prior);
    s.config = std::move(c);
    names_.push_back(s.config.name);
    slots_.push_back(std::move(s));
  }
  if (drs_.empty()) drs_.emplace_back();  // no estimator: DR still tells what is covered
}

const Estimator* EstimatorBank::estimator(const std::string& name) const {
  for (const auto& s : slots_)
    if (s.config.name == name) return s.estimator.get();
  return nullptr;
}

std::vector<RangeOutcome> EstimatorBank::add_dr(const DrSample& s) {
  // Validity and order do not depend on the model: every dead reckoner takes or refuses it.
  bool ok = true;
  for (auto& dr : drs_) ok = dr.add(s) && ok;
  if (!ok) {
    ++counters_.dr_rejected;
    return {};
  }
  if (!started_) {
    started_ = true;
    last_update_ns_ = s.stamp_ns;
    if (resume_) apply_resume(s.stamp_ns);
  }
  return drain();
}

void EstimatorBank::resume(const ResumeState& r) {
  if (started_) throw std::logic_error("EstimatorBank::resume after the first DR sample");
  resume_ = r;
}

void EstimatorBank::apply_resume(std::int64_t t_ns) {
  const ResumeState& r = *resume_;
  const double gap_s = std::max(0.0, static_cast<double>(t_ns - r.stamp_ns) * 1e-9);
  const Eigen::Vector2d moved =
      r.speed_mps * gap_s * Eigen::Vector2d(std::cos(r.heading_rad), std::sin(r.heading_rad));
  const double grow = (r.gap_speed_sigma_mps * gap_s) * (r.gap_speed_sigma_mps * gap_s);
  for (auto& s : slots_) {
    const auto it = r.estimators.find(s.config.name);
    if (it == r.estimators.end()) continue;
    Checkpoint carried = it->second;
    carried.x_m = it->second.x_m + moved;
    carried.p_m2 = it->second.p_m2 + grow * Eigen::Matrix2d::Identity();
    s.estimator->resume(carried);
  }
  resume_.reset();
}

std::vector<RangeOutcome> EstimatorBank::add_range(const RangeObs& obs) {
  ++counters_.ranges_in;
  if (!std::isfinite(obs.range_m) || !(obs.range_m > 0.0) || !obs.beacon_m.allFinite()) {
    ++counters_.ranges_invalid;
    return {};
  }
  if (started_ && obs.stamp_ns < last_update_ns_) {
    ++counters_.ranges_late;
    return {};
  }
  const auto it = std::upper_bound(
      pending_.begin(), pending_.end(), obs.stamp_ns,
      [](std::int64_t t, const RangeObs& o) { return t < o.stamp_ns; });
  pending_.insert(it, obs);
  return drain();
}

std::string EstimatorBank::add_sound_speed(std::int64_t stamp_ns, const std::vector<double>& depth_m,
                                           const std::vector<double>& c_mps) {
  std::string why = sound_speed_.add(stamp_ns, depth_m, c_mps);
  if (!why.empty()) {
    ++counters_.sound_speed_rejected;
    return why;
  }
  ++counters_.sound_speed_profiles;
  if (ranges_applied_ && stamp_ns <= last_update_ns_) ++counters_.sound_speed_late;
  return "";
}

std::vector<RangeOutcome> EstimatorBank::drain() {
  std::vector<RangeOutcome> out;
  std::size_t used = 0;
  while (used < pending_.size() && started_ && pending_[used].stamp_ns <= dead_reckoner().last_stamp_ns()) {
    apply(pending_[used], out);
    ++used;
  }
  pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(used));
  return out;
}

void EstimatorBank::record(const std::string& name, std::int64_t stamp_ns, const UpdateResult& r,
                           std::vector<RangeOutcome>& out) {
  if (r.accepted)
    ++counters_.accepted[name];
  else
    ++counters_.rejected[name][r.reason];
  if (r.resampled) ++counters_.pf_resamples;
  out.push_back({name, stamp_ns, r});
  last_outcome_[name] = out.back();
}

void EstimatorBank::apply(const RangeObs& in, std::vector<RangeOutcome>& out) {
  const double z = dead_reckoner().depth_at(in.stamp_ns);
  for (auto& s : slots_) {
    if (!s.estimator->uses_ranges()) continue;
    RangeObs obs = in;
    obs.sigma_m = s.config.range_model.sigma_at(obs.range_m);  // R_k from the assumed model
    if (s.config.sound_speed) correct_for_sound_speed(*s.config.sound_speed, sound_speed_.at(obs.stamp_ns), z, obs);
    s.estimator->predict(drs_[s.dr].between(last_update_ns_, obs.stamp_ns));
    record(s.config.name, obs.stamp_ns, s.estimator->update(obs, z), out);
  }
  last_update_ns_ = in.stamp_ns;
  ranges_applied_ = true;
  for (auto& dr : drs_) dr.forget_before(last_update_ns_);
}

std::vector<Estimate> EstimatorBank::estimates_at(std::int64_t t_ns) const {
  std::vector<Estimate> out;
  for (const auto& n : names_) {
    if (auto e = estimate_at(n, t_ns)) out.push_back(*e);
  }
  return out;
}

std::optional<Estimate> EstimatorBank::estimate_at(const std::string& name,
                                                   std::int64_t t_ns) const {
  if (!started_ || !dead_reckoner().covers(t_ns) || t_ns < last_update_ns_) return std::nullopt;
  const auto slot = std::find_if(slots_.begin(), slots_.end(),
                                 [&](const Slot& s) { return s.config.name == name; });
  if (slot == slots_.end()) return std::nullopt;
  Estimate e;
  e.estimator = name;
  e.stamp_ns = t_ns;
  e.depth_m = dead_reckoner().depth_at(t_ns);
  if (const auto a = counters_.accepted.find(name); a != counters_.accepted.end())
    e.ranges_accepted = a->second;
  if (const auto r = counters_.rejected.find(name); r != counters_.rejected.end())
    for (const auto& [why, n] : r->second) e.ranges_rejected += n;
  // Every applied range is at or before t_ns (checked above): the last one is the instant's.
  if (const auto o = last_outcome_.find(name); o != last_outcome_.end()) {
    e.last_range_stamp_ns = o->second.stamp_ns;
    e.last_range_accepted = o->second.result.accepted;
    e.last_range_reason = o->second.result.reason;
    e.last_range_innovation_m = o->second.result.innovation_m;
    e.last_range_nis = o->second.result.nis;
  }
  EstimatorState st = slot->estimator->estimate(drs_[slot->dr], last_update_ns_, t_ns);
  e.x_m = st.x_m;
  e.p_m2 = st.p_m2;
  e.n_eff = st.n_eff;
  e.initialised = st.initialised;
  e.extra = std::move(st.extra);
  return e;
}

}  // namespace sbnav::estimator
