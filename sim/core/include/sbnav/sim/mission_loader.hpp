#pragma once
/// @file
/// Mission files (YAML, yaml-cpp). Every key is declared with its unit and range; a bad value,
/// a missing required key or an unknown key raises MissionError naming the file, line, column
/// and dotted key, so a typo in a navigation config can never be silently ignored.

#include <stdexcept>
#include <string>

#include "sbnav/sim/mission.hpp"

namespace sbnav::sim {

class MissionError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Loads and validates a mission file.
Mission load_mission(const std::string& path);
/// Same from YAML text; `source` names it in messages.
Mission parse_mission(const std::string& yaml_text, const std::string& source);

}  // namespace sbnav::sim
