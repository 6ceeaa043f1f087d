// sbnav sim and sbnav estimators: one mission in process (sbnav sweep: cmd_sweep.cpp).

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <filesystem>
#include <iostream>

#include "commands.hpp"
#include "options.hpp"
#include "sbnav/sim/mission_loader.hpp"
#include "sbnav/sim/report.hpp"
#include "sbnav/sim/simulator.hpp"
#include "sbnav/sim/world.hpp"

namespace sbnav::cli {
namespace {

/// A progress bar on stderr, only when stderr is a terminal.
class ProgressBar {
 public:
  explicit ProgressBar(std::string label) : label_(std::move(label)), on_(isatty(2) == 1) {}
  void operator()(double f) {
    if (!on_) return;
    const int width = 40;
    const int filled = static_cast<int>(f * width);
    std::fprintf(stderr, "\r%s [%-*s] %3.0f%%", label_.c_str(), width,
                 std::string(static_cast<std::size_t>(filled), '#').c_str(), 100.0 * f);
    if (f >= 1.0) std::fprintf(stderr, "\r%*s\r", width + 20 + static_cast<int>(label_.size()), "");
    std::fflush(stderr);
  }

 private:
  std::string label_;
  bool on_;
};

}  // namespace

int cmd_sim(int argc, char** argv) {
  po::options_description desc("options");
  desc.add_options()("mission", po::value<std::string>()->required(), "mission YAML file")(
      "seed", po::value<std::uint64_t>(), "seed (default: the mission's)")(
      "out", po::value<std::string>(), "output folder (default: out/<mission>)")(
      "quiet,q", po::bool_switch(), "no table, no progress bar");
  po::positional_options_description pos;
  pos.add("mission", 1);
  auto p = parse_options(argc, argv, "sbnav sim MISSION.yaml [--seed N] [--out DIR]", desc, pos,
                         "Writes DIR/summary.json and DIR/estimates.csv and prints a result "
                         "table.\nExit status: 0 ok, 1 failure, 2 bad usage or invalid mission.");
  if (p.exit_status) return *p.exit_status;
  const auto mission = load_mission_arg(p.vm["mission"].as<std::string>());
  if (!mission) return 2;
  const std::uint64_t seed = p.vm.count("seed") ? p.vm["seed"].as<std::uint64_t>() : mission->seed;
  const std::string out = p.vm.count("out") ? p.vm["out"].as<std::string>() : "out/" + mission->name;
  const bool quiet = p.vm["quiet"].as<bool>();
  ProgressBar bar(mission->name);
  const auto result = sim::run_mission(*mission, seed, [&](double f) {
    if (!quiet) bar(f);
  });
  sim::write_outputs(*mission, result, out);
  if (!quiet) std::cout << sim::result_table(*mission, result) << "wrote " << out << "/summary.json, "
                        << out << "/estimates.csv\n";
  return 0;
}

int cmd_estimators(int argc, char** argv) {
  po::options_description desc("options");
  desc.add_options()("mission", po::value<std::string>()->required(), "mission YAML file")(
      "vehicle", po::value<std::string>()->required(), "AUV of the mission")(
      "world", po::value<std::string>(), "world (per-estimator missions: a filter's name; default: the first)")(
      "seed", po::value<std::uint64_t>(), "seed (default: the mission's)")(
      "out", po::value<std::string>(), "output file (default: stdout)");
  po::positional_options_description pos;
  pos.add("mission", 1);
  auto p = parse_options(argc, argv, "sbnav estimators MISSION.yaml --vehicle V [--world W] [--seed N] [--out FILE]",
                         desc, pos,
                         "Writes the estimators file of one vehicle of a mission: what its estimator\n"
                         "component runs (models, prior, filters), as sbnav run gives it. Exit status: 0 ok,\n"
                         "2 bad usage, invalid mission or unknown vehicle or world.");
  if (p.exit_status) return *p.exit_status;
  const auto mission = load_mission_arg(p.vm["mission"].as<std::string>());
  if (!mission) return 2;
  const std::uint64_t seed = p.vm.count("seed") ? p.vm["seed"].as<std::uint64_t>() : mission->seed;
  const std::string vehicle = p.vm["vehicle"].as<std::string>();
  const sim::AuvSpec* auv = nullptr;
  for (const auto& a : mission->auvs)
    if (a.name == vehicle) auv = &a;
  const auto plans = sim::plan_worlds(*mission);
  const sim::WorldPlan* plan = &plans.front();
  if (p.vm.count("world")) {
    plan = nullptr;
    for (const auto& w : plans)
      if (w.name == p.vm["world"].as<std::string>()) plan = &w;
  }
  if (!auv || !plan) {
    std::cerr << "sbnav estimators: no " << (auv ? "world" : "vehicle") << " of that name in " << mission->source << "\n";
    return 2;
  }
  const std::string text = sim::vehicle_estimators_yaml(*mission, sim::vehicle_estimators(*mission, *auv, seed, plan->enabled));
  if (!p.vm.count("out")) {
    std::cout << text;
    return 0;
  }
  std::ofstream out(p.vm["out"].as<std::string>());
  out << text;
  out.close();
  if (!out) {
    std::cerr << "sbnav estimators: cannot write " << p.vm["out"].as<std::string>() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace sbnav::cli
