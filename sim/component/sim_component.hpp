#pragma once
// The simulator component: runs the mission's worlds and publishes what the AUVs' sensors and
// modems would, plus GroundTruth; its worlds reach the estimator processes over DDS.

#include <memory>

#include "sbnav/runtime/dds/component.hpp"

namespace sbnav::sim {

std::unique_ptr<runtime::dds::Component> make_sim_component();

}  // namespace sbnav::sim
