#pragma once
// The PD6 DVL driver component (`dvl`): DvlVelocity, Attitude and Depth from a Teledyne RDI
// PD6 stream over TCP or serial. See README.md.

#include <memory>

#include "sbnav/runtime/component.hpp"

namespace sbnav::dvl {

std::unique_ptr<rt::Component> make_dvl_component();

}  // namespace sbnav::dvl
