#pragma once
/// @file
/// The simulator's sound speed profiles are the estimator's (sbnav/estimator/sound_speed.hpp):
/// the travel times it simulates and the corrections an estimator applies must come from one
/// implementation, and the estimator may not depend on the simulator.

#include "sbnav/estimator/sound_speed.hpp"

namespace sbnav::sim {
using est::load_profile_csv;
using est::parse_profile_csv;
using est::ProfileError;
using est::SoundSpeedProfile;
}  // namespace sbnav::sim
