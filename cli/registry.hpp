#pragma once
// Every component sbnav can run, by name: the top floor is the only code that knows them all.

#include "estimator_component.hpp"
#include "recorder_component.hpp"
#include "sbnav/runtime/component.hpp"
#include "sim_component.hpp"

namespace sbnav::cli {

inline rt::Registry component_registry() {
  rt::Registry r;
  r.add("sim", "simulator: AUVs, beacons, sensors and acoustic channel of a mission",
        simc::make_sim_component);
  r.add("estimator", "DR, EKF and PF of one vehicle", estimator::make_estimator_component);
  r.add("recorder", "every topic (or a list) into an MCAP bag", recorder::make_recorder_component);
  return r;
}

}  // namespace sbnav::cli
