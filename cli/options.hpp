#pragma once
// Shared option parsing for the subcommands (Boost.Program_options) and mission arguments.

#include <boost/program_options.hpp>
#include <cstdio>
#include <iostream>
#include <optional>
#include <string>

#include "sbnav/common/paths.hpp"
#include "sbnav/sim/mission_loader.hpp"

namespace sbnav::cli {

namespace po = boost::program_options;

/// Parses argv with `desc` (+ --help) and `positional`. Returns the variables, or an exit
/// status: 0 after printing help, 2 after a usage error.
struct Parsed {
  po::variables_map vm;
  std::optional<int> exit_status;
};

inline Parsed parse_options(int argc, char** argv, const std::string& usage_line,
                            po::options_description desc,
                            const po::positional_options_description& positional,
                            const std::string& details = {}) {
  Parsed p;
  desc.add_options()("help,h", "show this help");
  try {
    po::store(po::command_line_parser(argc, argv).options(desc).positional(positional).run(), p.vm);
    if (p.vm.count("help")) {
      std::cout << "usage: " << usage_line << "\n\n" << desc << "\n";
      if (!details.empty()) std::cout << details << "\n";
      p.exit_status = 0;
      return p;
    }
    po::notify(p.vm);
  } catch (const po::error& e) {
    std::cerr << "sbnav " << argv[0] << ": " << e.what() << "\nusage: " << usage_line
              << "\n(try --help)\n";
    p.exit_status = 2;
  }
  return p;
}

/// Loads a mission, printing why it is invalid and returning nullopt (exit status 2) if it is.
inline std::optional<sim::Mission> load_mission_arg(const std::string& path) {
  try {
    return sim::load_mission(paths::resolve_input(path));
  } catch (const sim::MissionError& e) {
    std::cerr << "sbnav: invalid mission: " << e.what() << "\n";
    return std::nullopt;
  }
}

}  // namespace sbnav::cli
