#pragma once
// `pd6_emulator`: a Teledyne RDI DVL with PD6 output on TCP, fed by a vehicle's GroundTruth.

#include <memory>

#include "sbnav/runtime/component.hpp"

namespace sbnav::emu {

std::unique_ptr<rt::Component> make_pd6_emulator_component();

}  // namespace sbnav::emu
