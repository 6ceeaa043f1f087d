#pragma once
/// @file
/// Parameter grids of a study (`sbnav sweep --grid KEY=V1,V2,...`): keys are dotted paths into
/// the mission YAML (list entries by their `name` or by index), values YAML scalars kept as
/// written. A grid point sets one value per key on the parsed YAML tree and then runs the
/// normal mission loader, so a bad value gets the loader's own message.

#include <cstddef>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "sbnav/sim/mission.hpp"

namespace sbnav::sim {

/// A grid argument or a grid key that does not fit the mission (unknown key, not a value,
/// duplicate). The message says what is wrong and what there is instead.
class GridError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct GridAxis {
  std::string key;                  ///< dotted path, as given
  std::vector<std::string> values;  ///< YAML scalars, as given
};

/// One key = value per axis, in axis order.
using GridPoint = std::vector<std::pair<std::string, std::string>>;

/// Parses "KEY=V1,V2,...". Throws GridError for a missing '=', an empty key, an empty list or
/// value, or a value given twice.
GridAxis parse_grid_arg(const std::string& arg);

/// Every combination of the axes' values, the first axis varying slowest (row-major). No axes:
/// one point with no assignments.
std::vector<GridPoint> grid_points(const std::vector<GridAxis>& axes);

/// The index of each axis's value in `grid_points(axes)[point]`.
std::vector<std::size_t> grid_coordinates(const std::vector<GridAxis>& axes, std::size_t point);

/// Parses the mission text, sets every assignment and loads the result (mission_loader.hpp).
/// Throws GridError when a key does not lead to a value of the mission file (naming the part
/// of the path that is missing and the keys or entries there), and MissionError with the
/// loader's message (file:line:column: 'key': ...) when the value is not valid.
Mission parse_mission_at(const std::string& yaml_text, const std::string& source,
                         const GridPoint& point);

/// Checks that no two axes name the same value of the mission (also when spelled differently,
/// `beacons.0.depth_m` and `beacons.asv1.depth_m`) and that every key leads to a value.
/// Throws GridError.
void check_grid_keys(const std::string& yaml_text, const std::string& source,
                     const std::vector<GridAxis>& axes);

}  // namespace sbnav::sim
