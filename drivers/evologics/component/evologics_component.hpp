#pragma once
// The EvoLogics S2C modem driver component (`evologics`): vehicle role (ranging cycles ->
// AcousticRange) or beacon role (answers pings with its position). See ../README.md.

#include <memory>

#include "sbnav/runtime/dds/component.hpp"

namespace sbnav::drivers::evologics {

std::unique_ptr<runtime::dds::Component> make_component();

}  // namespace sbnav::drivers::evologics
