#pragma once
// The mission loader's reader of a parsed YAML tree, for the grid (grid.cpp), which edits the
// tree before reading it. Throws yaml::SchemaError and YAML::Exception like the loader.

#include <yaml-cpp/yaml.h>

#include <string>

#include "sbnav/sim/mission.hpp"

namespace sbnav::sim::detail {

Mission read_mission_tree(const YAML::Node& root, const std::string& source);

}  // namespace sbnav::sim::detail
