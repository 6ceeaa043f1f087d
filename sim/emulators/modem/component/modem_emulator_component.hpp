#pragma once
// `modem_emulator`: N emulated EvoLogics modems on TCP ports, linked by an acoustic channel
// whose geometry comes from the simulator's GroundTruth topics.

#include <memory>

#include "sbnav/runtime/component.hpp"

namespace sbnav::emu {

std::unique_ptr<rt::Component> make_modem_emulator_component();

}  // namespace sbnav::emu
