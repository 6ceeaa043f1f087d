#pragma once
// The gpsd component: a gpsd client (libgps) publishing GnssFix on rt/sbnav/[ns/]<vehicle>/gnss
// and its Health; reconnects with exponential back-off when gpsd goes away.

#include <memory>

#include "sbnav/runtime/dds/component.hpp"

namespace sbnav::drivers::gpsd {

std::unique_ptr<runtime::dds::Component> make_component();

}  // namespace sbnav::drivers::gpsd
