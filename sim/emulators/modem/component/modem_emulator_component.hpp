#pragma once
// `modem_emulator`: N emulated EvoLogics modems on TCP ports, linked by an acoustic channel
// whose geometry comes from the simulator's GroundTruth topics.

#include <memory>

#include "sbnav/runtime/dds/component.hpp"

namespace sbnav::sim::emulators::modem {

std::unique_ptr<runtime::dds::Component> make_modem_emulator_component();

}  // namespace sbnav::sim::emulators::modem
