#pragma once
// The bridge component: every DDS topic it discovers, and the derived Foxglove channels, served
// to Foxglove (or Lichtblick) over the Foxglove WebSocket protocol. `sbnav run --live`,
// `sbnav bag play --live` and the vehicle launch files start it.

#include <memory>

#include "sbnav/runtime/dds/component.hpp"

namespace sbnav::bridge {

std::unique_ptr<runtime::dds::Component> make_bridge_component();

}  // namespace sbnav::bridge
