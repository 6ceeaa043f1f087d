#pragma once
// What the estimator component puts on the wire and on disk: an estimate as a NavEstimate,
// and the checkpoint JSON a restarted process resumes from. Apart from the component so that
// tests check them without DDS.

#include <sbnav/msg/NavEstimate.h>

#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "sbnav/estimator/bank.hpp"
#include "sbnav/estimator/fusion.hpp"

namespace sbnav::estimator {

/// NavEstimate's bounds (idl/sbnav/msg/NavEstimate.idl).
inline constexpr std::size_t kMaxExtraStates = 8;
inline constexpr std::size_t kMaxExtraNameChars = 32;

/// Why an estimate's extra states cannot go out (more than the bound, a name empty or longer
/// than its bound), or "" when they can.
std::string extra_states_problem(const std::vector<estimator::ExtraState>& extra);

/// The message of `e`. Extra states with a problem are left out (the position still goes out;
/// the caller counts it), non-finite values and sigmas go out as they are: "not known".
msg::NavEstimate to_msg(const estimator::Estimate& e);

/// The checkpoint of an instant: the estimates last published (extra states included) and the
/// DR velocity, as JSON (doubles printed round-trip exact; NaN as null).
nlohmann::json checkpoint_json(const std::map<std::string, msg::NavEstimate>& last, const estimator::DrSample& dr);

/// Reads a checkpoint back; throws std::runtime_error naming what is wrong. A checkpoint
/// written before extra states existed has none: the estimators resume without.
estimator::ResumeState resume_from(const nlohmann::json& j);

}  // namespace sbnav::estimator
