#pragma once
// The EvoLogics S2C modem driver component (`modem`): vehicle role (ranging cycles ->
// AcousticRange) or beacon role (answers pings with its position). See ../README.md.

#include <memory>

#include "sbnav/runtime/component.hpp"

namespace sbnav::modem {

std::unique_ptr<rt::Component> make_modem_component();

}  // namespace sbnav::modem
