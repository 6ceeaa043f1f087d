// sbnav sim and sbnav sweep: the in-process simulation.

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <filesystem>
#include <iostream>
#include <thread>

#include "commands.hpp"
#include "options.hpp"
#include "sbnav/sim/mission_loader.hpp"
#include "sbnav/sim/report.hpp"
#include "sbnav/sim/simulator.hpp"
#include "sbnav/sim/sweep.hpp"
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

int cmd_sweep(int argc, char** argv) {
  po::options_description desc("options");
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  desc.add_options()("mission", po::value<std::string>()->required(), "mission YAML file")(
      "runs", po::value<int>()->required(), "number of seeds")(
      "jobs,j", po::value<int>()->default_value(cores), "threads")(
      "first-seed", po::value<std::uint64_t>(), "first seed (default: the mission's)")(
      "out", po::value<std::string>(), "output folder (default: out/<mission>-sweep)");
  po::positional_options_description pos;
  pos.add("mission", 1);
  auto p = parse_options(argc, argv, "sbnav sweep MISSION.yaml --runs N [--jobs J] [--out DIR]",
                         desc, pos,
                         "Runs seeds first..first+N-1, writes DIR/sweep.json (per-seed summaries "
                         "and statistics)\nand prints median / p95 of RMS and final error.");
  if (p.exit_status) return *p.exit_status;
  const int runs = p.vm["runs"].as<int>();
  const int jobs = p.vm["jobs"].as<int>();
  if (runs < 1 || jobs < 1) {
    std::cerr << "sbnav sweep: --runs and --jobs must be >= 1\n";
    return 2;
  }
  const auto mission = load_mission_arg(p.vm["mission"].as<std::string>());
  if (!mission) return 2;
  const std::uint64_t first = p.vm.count("first-seed") ? p.vm["first-seed"].as<std::uint64_t>()
                                                       : mission->seed;
  std::vector<std::uint64_t> seeds;
  for (int i = 0; i < runs; ++i) seeds.push_back(first + static_cast<std::uint64_t>(i));
  const auto result = sim::run_sweep(*mission, seeds, jobs);
  const auto j = sim::sweep_json(*mission, result);
  const std::string out =
      p.vm.count("out") ? p.vm["out"].as<std::string>() : "out/" + mission->name + "-sweep";
  std::filesystem::create_directories(out);
  {
    std::ofstream f(out + "/sweep.json");
    f << j.dump(2) << "\n";
    if (!f) throw std::runtime_error("cannot write " + out + "/sweep.json");
  }
  std::printf("mission %s  %d seeds from %llu  %.2f s on %d threads\n", mission->name.c_str(),
              runs, static_cast<unsigned long long>(first), result.wall_s, jobs);
  std::printf("%-10s %-11s %10s %10s %10s %10s\n", "vehicle", "est", "rms_med", "rms_p95",
              "final_med", "final_p95");
  for (const auto& [vehicle, ests] : j["stats"].items()) {
    for (const auto& [est, s] : ests.items()) {
      std::printf("%-10s %-11s %10.2f %10.2f %10.2f %10.2f\n", vehicle.c_str(), est.c_str(),
                  s["rms_m"]["median"].get<double>(), s["rms_m"]["p95"].get<double>(),
                  s["final_m"]["median"].get<double>(), s["final_m"]["p95"].get<double>());
    }
  }
  std::printf("wrote %s/sweep.json\n", out.c_str());
  return 0;
}

}  // namespace sbnav::cli
