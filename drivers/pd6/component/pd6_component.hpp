#pragma once
// The PD6 DVL driver component (`pd6`): DvlVelocity, Attitude and Depth from a Teledyne RDI
// PD6 stream over TCP or serial. See ../README.md.

#include <memory>

#include "sbnav/runtime/dds/component.hpp"

namespace sbnav::drivers::pd6 {

std::unique_ptr<runtime::dds::Component> make_component();

}  // namespace sbnav::drivers::pd6
