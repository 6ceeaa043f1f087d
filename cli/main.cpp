// sbnav: the one executable. The only code that knows every subsystem.

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <functional>
#include <iostream>
#include <map>
#include <string>

#include "sbnav/common/version.hpp"
#include "commands.hpp"
#include "sbnav/common/log.hpp"

namespace {

struct Command {
  std::function<int(int, char**)> run;
  const char* summary;
};

const std::map<std::string, Command>& commands() {
  static const std::map<std::string, Command> table = {
      {"sim", {sbnav::cli::cmd_sim, "run a mission in one process (no DDS) and report errors"}},
      {"sweep", {sbnav::cli::cmd_sweep, "Monte Carlo over seeds and parameter grids, on all cores; shards, merge, plot"}},
      {"bound", {sbnav::cli::cmd_bound, "posterior Cramer-Rao bound of each estimator's model along the simulated truth"}},
      {"estimators", {sbnav::cli::cmd_estimators, "a vehicle's estimators file (models, prior, filters) from a mission"}},
      {"bench", {sbnav::cli::cmd_bench, "micro-benchmarks (bench pf)"}},
      {"run", {sbnav::cli::cmd_run, "run a mission over DDS, every component its own process"}},
      {"component", {sbnav::cli::cmd_component, "run one or several components in this process"}},
      {"launch", {sbnav::cli::cmd_launch, "start, supervise and stop the processes of a launch file"}},
      {"bag", {sbnav::cli::cmd_bag, "record, play, info, cat and recover MCAP bags"}},
      {"render", {sbnav::cli::cmd_render, "trajectory and error images of a bag, like the paper's figures"}},
      {"replay", {sbnav::cli::cmd_replay, "re-estimate a recorded mission and compare with its bag"}},
      {"soundspeed", {sbnav::cli::cmd_soundspeed, "effective (harmonic-mean) sound speed of a profile between two depths"}},
  };
  return table;
}

void usage(std::FILE* to) {
  std::fprintf(to,
               "usage: sbnav <command> [options]   (sbnav <command> --help for its options)\n\n"
               "Single-beacon AUV navigation: EKF and particle filter on ranges to a moving "
               "beacon.\n\ncommands:\n");
  for (const auto& [name, c] : commands()) std::fprintf(to, "  %-10s %s\n", name.c_str(), c.summary);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    usage(stderr);
    return 2;
  }
  const std::string name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    usage(stdout);
    return 0;
  }
  if (name == "--version") {
    std::printf("sbnav %s\ncommit %s%s\n", sbnav::version::full(), sbnav::version::commit(),
                sbnav::version::dirty() ? " (with uncommitted changes)" : "");
    return 0;
  }
  const auto it = commands().find(name);
  if (it == commands().end()) {
    std::fprintf(stderr, "sbnav: unknown command '%s'\n\n", name.c_str());
    usage(stderr);
    return 2;
  }
  try {
    // Components log what they did at info (to their log files under sbnav run and launch);
    // the other commands talk to a terminal and log warnings only. $SBNAV_LOG overrides both.
    // The launcher names each process it starts ($SBNAV_PROCESS_NAME).
    const char* proc = std::getenv("SBNAV_PROCESS_NAME");
    sbnav::log::init(proc && *proc ? std::string(proc) : "sbnav_" + name,
                     name == "component" ? spdlog::level::info : spdlog::level::warn);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "sbnav: %s\n", e.what());
    return 2;
  }
  try {
    return it->second.run(argc - 1, argv + 1);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sbnav %s: error: %s\n", name.c_str(), e.what());
    return 1;
  }
}
