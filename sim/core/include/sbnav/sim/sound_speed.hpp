#pragma once
/// @file
/// The simulator's sound speed profiles are the estimator's (sbnav/estimator/sound_speed.hpp):
/// the travel times it simulates and the corrections an estimator applies must come from one
/// implementation, and the estimator may not depend on the simulator.

#include "sbnav/estimator/sound_speed.hpp"

namespace sbnav::sim {
using estimator::load_profile_csv;
using estimator::parse_profile_csv;
using estimator::ProfileError;
using estimator::SoundSpeedProfile;
}  // namespace sbnav::sim
