// sbnav bound: the posterior Cramer-Rao bound of each estimator's model along the simulated
// truth (sbnav/sim/bound_report.hpp), before any sea trial.

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "commands.hpp"
#include "options.hpp"
#include "sbnav/sim/bound_report.hpp"
#include "sbnav/sim/simulator.hpp"

namespace sbnav::cli {

int cmd_bound(int argc, char** argv) {
  po::options_description desc("options");
  desc.add_options()("mission", po::value<std::string>()->required(), "mission YAML file")(
      "seed", po::value<std::uint64_t>(), "seed (default: the mission's)")(
      "out", po::value<std::string>(), "output folder (default: out/<mission>-bound)")(
      "quiet,q", po::bool_switch(), "no table");
  po::positional_options_description pos;
  pos.add("mission", 1);
  auto p = parse_options(
      argc, argv, "sbnav bound MISSION.yaml [--seed N] [--out DIR]", desc, pos,
      "Simulates the mission (as sbnav sim) and writes DIR/bound.json: per vehicle and estimator\n"
      "with a state model, the posterior Cramer-Rao bound of that model along its world's truth\n"
      "(rms_m, final_m, rms_after_1h_m: the 1-sigma-equivalent horizontal bound, sqrt of the\n"
      "trace of the position block, over the ranging cycles) and its series. How well can this\n"
      "setup possibly do? Plain DR has no model, no bound.\n"
      "Exit status: 0 ok, 1 failure, 2 bad usage or invalid mission.");
  if (p.exit_status) return *p.exit_status;
  const auto mission = load_mission_arg(p.vm["mission"].as<std::string>());
  if (!mission) return 2;
  const std::uint64_t seed = p.vm.count("seed") ? p.vm["seed"].as<std::uint64_t>() : mission->seed;
  const std::string out = p.vm.count("out") ? p.vm["out"].as<std::string>() : "out/" + mission->name + "-bound";
  const auto result = sim::run_mission(*mission, seed);
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) {
    std::cerr << "sbnav bound: cannot create " << out << ": " << ec.message() << "\n";
    return 1;
  }
  sim::write_bound_json(*mission, result, out + "/bound.json");
  if (!p.vm["quiet"].as<bool>()) {
    const auto j = sim::bound_json(*mission, result);
    std::printf("mission %s  seed %llu  posterior bound along each world's truth\n", mission->name.c_str(),
                static_cast<unsigned long long>(seed));
    std::printf("%-10s %-10s %9s %9s %12s  %s\n", "vehicle", "est", "rms_m", "final_m", "rms_>1h_m", "states");
    for (const auto& [v, ests] : j["vehicles"].items()) {
      for (const auto& [e, b] : ests.items()) {
        std::string states;
        for (const auto& s : b["states"]) states += (states.empty() ? "" : ",") + s.get<std::string>();
        std::printf("%-10s %-10s %9.3f %9.3f %12.3f  %s\n", v.c_str(), e.c_str(), b["rms_m"].get<double>(),
                    b["final_m"].get<double>(),
                    b["rms_after_1h_m"].is_number() ? b["rms_after_1h_m"].get<double>() : std::nan(""),
                    states.c_str());
      }
    }
    std::printf("wrote %s/bound.json\n", out.c_str());
  }
  return 0;
}

}  // namespace sbnav::cli
