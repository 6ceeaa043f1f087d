// sbnav run: every component of a mission in its own OS process, over DDS, through the launcher.

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "commands.hpp"
#include "options.hpp"
#include "sbnav/launch/supervisor.hpp"
#include "sbnav/runtime/dds.hpp"
#include "sbnav/sim/mission_loader.hpp"
#include "sbnav/sim/world.hpp"

namespace sbnav::cli {
namespace fs = std::filesystem;
namespace {

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  if (!in) throw std::runtime_error("missing " + p.string());
  return nlohmann::json::parse(in);
}

void write_yaml(const fs::path& p, const std::vector<std::pair<std::string, std::string>>& kv) {
  std::ofstream out(p);
  for (const auto& [k, v] : kv) out << k << ": " << v << "\n";
  if (!out) throw std::runtime_error("cannot write " + p.string());
}

std::string quoted(const std::string& s) { return nlohmann::json(s).dump(); }

}  // namespace

int cmd_run(int argc, char** argv) {
  po::options_description desc("options");
  desc.add_options()("mission", po::value<std::string>()->required(), "mission YAML file")(
      "seed", po::value<std::uint64_t>(), "seed (default: the mission's)")(
      "out", po::value<std::string>(), "output folder (default: out/<mission>-run)")(
      "rate", po::value<double>()->default_value(0.0), "pace at R x real time (0: as fast as the readers allow)")(
      "timeout", po::value<double>()->default_value(120.0), "longest wait for discovery or an estimate (s)")(
      "quiet,q", po::bool_switch(), "no table");
  po::positional_options_description pos;
  pos.add("mission", 1);
  auto p = parse_options(argc, argv, "sbnav run MISSION.yaml [--seed N] [--out DIR] [--rate R]", desc, pos,
                         "Starts the simulator and one estimator process per vehicle and world through\n"
                         "the launcher, runs the mission over DDS, stops them, and writes DIR/summary.json\n"
                         "(as sbnav sim, plus messages per topic and the processes) and DIR/estimates.csv.\n"
                         "Exit status: 0 ok, 1 failure or lost messages, 2 bad usage or invalid mission.");
  if (p.exit_status) return *p.exit_status;
  const fs::path mission_path = fs::absolute(p.vm["mission"].as<std::string>());
  const auto loaded = load_mission_arg(mission_path.string());
  if (!loaded) return 2;
  const sim::Mission& m = *loaded;
  const std::uint64_t seed = p.vm.count("seed") ? p.vm["seed"].as<std::uint64_t>() : m.seed;
  const fs::path out = fs::absolute(p.vm.count("out") ? p.vm["out"].as<std::string>() : "out/" + m.name + "-run");
  const double rate = p.vm["rate"].as<double>();
  const double timeout = p.vm["timeout"].as<double>();
  if (rate < 0.0 || !(timeout > 0.0)) {
    std::cerr << "sbnav run: --rate must be >= 0 and --timeout > 0\n";
    return 2;
  }
  fs::create_directories(out / "params");
  fs::create_directories(out / "logs");
  for (const auto& f : fs::directory_iterator(out))
    if (f.path().filename().string().rfind("stats-", 0) == 0) fs::remove(f.path());

  launch::LaunchSpec spec;
  spec.name = m.name;
  spec.grace_s = 10.0;
  // A domain of its own, so that concurrent runs (tests, CI) never see each other.
  const char* dom = std::getenv("SBNAV_DOMAIN");
  spec.env["SBNAV_DOMAIN"] = dom && *dom ? dom : std::to_string(1 + ::getpid() % 200);
  launch::ProcessSpec sim_proc;
  sim_proc.name = "sim";
  sim_proc.role = launch::Role::kMain;
  sim_proc.restart.max_restarts = 0;
  sim_proc.output = launch::Output::kFile;
  sim_proc.output_path = (out / "logs" / "sim.log").string();
  write_yaml(out / "params" / "sim.yaml",
             {{"mission", quoted(mission_path.string())}, {"seed", std::to_string(seed)},
              {"out", quoted(out.string())}, {"rate", std::to_string(rate)},
              {"timeout_s", std::to_string(timeout)}});
  sim_proc.command = {"sbnav", "component", "sim", "--params", (out / "params" / "sim.yaml").string()};
  spec.processes.push_back(sim_proc);
  for (const auto& plan : sim::plan_worlds(m)) {
    const std::string ns = m.world_mode == sim::WorldMode::kShared ? "" : plan.name;
    for (const auto& a : m.auvs) {
      launch::ProcessSpec e;
      e.name = "estimator_" + (ns.empty() ? "" : ns + "_") + a.name;
      e.role = launch::Role::kService;
      e.restart.max_restarts = 0;  // a restarted estimator cannot rejoin a lockstep run yet
      e.output = launch::Output::kFile;
      e.output_path = (out / "logs" / (e.name + ".log")).string();
      const fs::path params = out / "params" / (e.name + ".yaml");
      write_yaml(params, {{"mission", quoted(mission_path.string())}, {"seed", std::to_string(seed)},
                          {"world", quoted(plan.name)}, {"vehicle", quoted(a.name)}, {"ns", quoted(ns)},
                          {"stats_file", quoted((out / ("stats-" + e.name + ".json")).string())}});
      e.command = {"sbnav", "component", "estimator", "--params", params.string()};
      spec.processes.push_back(e);
    }
  }
  std::ofstream launch_log(out / "logs" / "launch.log");
  launch::SupervisorOptions opts;
  opts.log = &launch_log;
  launch::Supervisor sup(spec, opts);
  const launch::LaunchReport rep = sup.run();
  if (!rep.ok()) {
    std::cerr << "sbnav run: " << rep.message << "\n" << rep.table() << "logs in " << (out / "logs").string() << "\n";
    return rep.exit_status() == 0 ? 1 : rep.exit_status();
  }
  // Merge the processes' message counters into summary.json.
  nlohmann::json summary = read_json(out / "summary.json");
  nlohmann::json published = nlohmann::json::object(), received = nlohmann::json::object();
  for (const auto& f : fs::directory_iterator(out)) {
    const std::string n = f.path().filename().string();
    if (n.rfind("stats-", 0) != 0) continue;
    const auto s = read_json(f.path());
    for (const auto& [t, v] : s["published"].items()) published[t] = v;
    for (const auto& [t, v] : s["received"].items()) received[t] = v;
  }
  nlohmann::json messages = nlohmann::json::object();
  std::uint64_t lost = 0, total = 0;
  for (const auto& [t, v] : published.items()) {
    nlohmann::json e;
    e["published"] = v;
    if (received.contains(t)) {
      e["received"] = received[t];
      const auto pub = v.get<std::uint64_t>(), rec = received[t].get<std::uint64_t>();
      lost += pub > rec ? pub - rec : 0;
      total += pub;
    } else {
      e["received"] = nullptr;  // no reader in this run (health, ground truth)
    }
    messages[t] = e;
  }
  summary["messages"] = messages;
  summary["messages_lost"] = lost;
  nlohmann::json procs = nlohmann::json::array();
  for (const auto& pr : rep.processes)
    procs.push_back({{"name", pr.name}, {"pids", pr.pids}, {"restarts", pr.restarts},
                     {"exit", pr.last.describe()}});
  summary["processes"] = procs;
  summary["launch_wall_s"] = rep.wall_s;
  std::ofstream(out / "summary.json") << summary.dump(2) << "\n";
  if (!p.vm["quiet"].as<bool>()) {
    std::printf("mission %s  seed %llu  over DDS in %zu processes, %.2f s\n", m.name.c_str(),
                static_cast<unsigned long long>(seed), rep.processes.size(), rep.wall_s);
    std::printf("%-10s %-4s %9s %9s %9s\n", "vehicle", "est", "rms_m", "max_m", "final_m");
    for (const auto& [v, ests] : summary["vehicles"].items())
      for (const auto& [e, s] : ests.items())
        std::printf("%-10s %-4s %9.2f %9.2f %9.2f\n", v.c_str(), e.c_str(), s["rms_m"].get<double>(),
                    s["max_m"].get<double>(), s["final_m"].get<double>());
    std::printf("messages: %llu published on read topics, %llu lost\nwrote %s/summary.json\n",
                static_cast<unsigned long long>(total), static_cast<unsigned long long>(lost), out.c_str());
  }
  return lost == 0 ? 0 : 1;
}

}  // namespace sbnav::cli
