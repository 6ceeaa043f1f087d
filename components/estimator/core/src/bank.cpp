#include "sbnav/estimator/bank.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Eigenvalues>

namespace sbnav::est {

EstimatorBank::EstimatorBank(BankConfig cfg) : cfg_(cfg), dr_(cfg.dr_model) {
  const double s2 = cfg_.initial_sigma_m * cfg_.initial_sigma_m;
  p0_ = s2 * Eigen::Matrix2d::Identity();
  dr_origin_m_ = cfg_.initial_m;
  if (cfg_.dr) names_.push_back("dr");
  if (cfg_.ekf) {
    names_.push_back("ekf");
    ekf_ = std::make_unique<Ekf>(cfg_.ekf_config);
    ekf_->init(cfg_.initial_m, p0_);
  }
  if (cfg_.pf) {
    names_.push_back("pf");
    pf_ = std::make_unique<ParticleFilter>(cfg_.pf_config, cfg_.pf_seed);
    if (cfg_.pf_config.init == PfInit::kDisc) {
      const double radius =
          cfg_.pf_config.disc_radius_m > 0.0 ? cfg_.pf_config.disc_radius_m
                                             : 2.0 * cfg_.initial_sigma_m;
      pf_->init_disc(cfg_.initial_m, radius);
    }
  }
}

std::vector<RangeOutcome> EstimatorBank::add_dr(const DrSample& s) {
  if (!dr_.add(s)) {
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
  auto carried = [&](const ResumeState::Entry& e) {
    ResumeState::Entry out = e;
    out.x_m = e.x_m + moved;
    out.p_m2 = e.p_m2 + grow * Eigen::Matrix2d::Identity();
    return out;
  };
  if (auto it = r.estimators.find("dr"); it != r.estimators.end()) {
    const auto e = carried(it->second);
    dr_origin_m_ = e.x_m;
    p0_ = e.p_m2;
  }
  if (auto it = r.estimators.find("ekf"); it != r.estimators.end() && ekf_) {
    const auto e = carried(it->second);
    ekf_->init(e.x_m, e.p_m2);
  }
  if (auto it = r.estimators.find("pf"); it != r.estimators.end() && pf_ && it->second.initialised) {
    const auto e = carried(it->second);
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(e.p_m2);
    const double sigma_m = std::sqrt(std::max(eig.eigenvalues().maxCoeff(), 1e-6));
    pf_->init_disc(e.x_m, 2.5 * sigma_m);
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

std::vector<RangeOutcome> EstimatorBank::drain() {
  std::vector<RangeOutcome> out;
  std::size_t used = 0;
  while (used < pending_.size() && started_ && pending_[used].stamp_ns <= dr_.last_stamp_ns()) {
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
  out.push_back({name, stamp_ns, r});
  last_outcome_[name] = out.back();
}

void EstimatorBank::apply(const RangeObs& in, std::vector<RangeOutcome>& out) {
  RangeObs obs = in;
  obs.sigma_m = cfg_.range_model.sigma_at(obs.range_m);  // R_k from the assumed model
  const double z = dr_.depth_at(obs.stamp_ns);
  const Displacement d = dr_.between(last_update_ns_, obs.stamp_ns);
  if (ekf_) {
    ekf_->predict(d);
    const UpdateResult r = ekf_->correct(obs, z);
    record("ekf", obs.stamp_ns, r, out);
  }
  if (pf_) {
    UpdateResult r;
    if (!pf_->initialised()) {
      pf_->init_ring(obs, z);  // (a): the first range places the ring
      r.accepted = true;
      r.reason.clear();
      r.n_eff = pf_->n_eff();
    } else {
      pf_->predict(d);
      r = pf_->correct(obs, z);
    }
    if (r.resampled) ++counters_.pf_resamples;
    record("pf", obs.stamp_ns, r, out);
  }
  last_update_ns_ = obs.stamp_ns;
  dr_.forget_before(last_update_ns_);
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
  if (!started_ || !dr_.covers(t_ns) || t_ns < last_update_ns_) return std::nullopt;
  Estimate e;
  e.estimator = name;
  e.stamp_ns = t_ns;
  e.depth_m = dr_.depth_at(t_ns);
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
  // Plain DR from the dive point, its covariance N over the whole mission: the "dr" estimator,
  // and what a ring-initialised PF reports before its first range.
  auto dead_reckoned = [&] {
    e.x_m = dr_origin_m_ + dr_.position_at(t_ns);
    e.p_m2 = p0_ + dr_.cumulative_covariance(t_ns);
    return e;
  };
  if (name == "dr") return dead_reckoned();
  const Displacement d = dr_.between(last_update_ns_, t_ns);
  if (name == "ekf" && ekf_) {
    e.x_m = ekf_->x() + d.d_m;
    e.p_m2 = ekf_->p() + d.cov_m2;
    return e;
  }
  if (name == "pf" && pf_) {
    if (!pf_->initialised()) {
      e.initialised = false;
      return dead_reckoned();
    }
    e.x_m = pf_->estimate() + d.d_m;
    e.p_m2 = pf_->covariance() + d.cov_m2;
    e.n_eff = pf_->n_eff();
    return e;
  }
  return std::nullopt;
}

}  // namespace sbnav::est
