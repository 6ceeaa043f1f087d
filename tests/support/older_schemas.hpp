#pragma once
// Schemas as older bags embed them, for the tests of the upgrade of their payloads
// (recorder/schema upgrade.hpp, the player).

namespace sbnav::test {

/// sbnav::msg::DvlVelocity before `water_track` was appended.
inline constexpr const char* kDvlVelocityBeforeWaterTrack = R"(module sbnav { module msg {
struct DvlVelocity {
  long long stamp_ns;
  double vx_mps;
  double vy_mps;
  double vz_mps;
  boolean valid;
  double bottom_range_m;
};
}; };)";

}  // namespace sbnav::test
