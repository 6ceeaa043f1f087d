#pragma once
// The bridge's own live map: one HTML page, served at http://HOST:PORT/, that speaks the
// Foxglove WebSocket protocol to the same server and draws every foxglove.LocationFix channel
// as a track in metres about the mission datum. For a browser without Foxglove at hand.

#include <string>

namespace sbnav::bridge {

const std::string& live_page_html();

}  // namespace sbnav::bridge
