// sbnav sweep plot: images of a sweep.json.

#include <iostream>

#include "commands.hpp"

namespace sbnav::cli {

int cmd_sweep_plot(int, char**) {
  std::cerr << "sbnav sweep plot: not available yet\n";
  return 2;
}

}  // namespace sbnav::cli
