// sbnav run: every component of a mission in its own OS process, over DDS, through the launcher.

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>

#include "commands.hpp"
#include "sbnav/recorder/mcap/mcap.hpp"
#include "sbnav/recorder/mcap/recover.hpp"
#include "options.hpp"
#include "sbnav/runtime/launch/supervisor.hpp"
#include "sbnav/runtime/dds/dds.hpp"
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

std::string number_text(double v) {
  std::ostringstream o;
  o.precision(17);
  o << v;
  return o.str();
}

/// Why `port` on `bind` cannot be listened on, or "" when it can (tried and closed at once).
std::string live_port_problem(const std::string& bind, int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return std::strerror(errno);
  const int one = 1;
  ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  std::string why;
  if (::inet_pton(AF_INET, bind.c_str(), &a.sin_addr) != 1) {
    why = "--live-bind '" + bind + "' is not an IPv4 address";
  } else if (::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0 || ::listen(fd, 1) != 0) {
    why = errno == EADDRINUSE ? "the port is taken on " + bind + " (address already in use)"
                              : "cannot listen on " + bind + ": " + std::strerror(errno);
  }
  ::close(fd);
  return why;
}

}  // namespace

int cmd_run(int argc, char** argv) {
  po::options_description desc("options");
  desc.add_options()("mission", po::value<std::string>()->required(), "mission YAML file")(
      "seed", po::value<std::uint64_t>(), "seed (default: the mission's)")(
      "out", po::value<std::string>(), "output folder (default: out/<mission>-run)")(
      "rate", po::value<double>()->default_value(0.0), "pace at R x real time (0: as fast as the readers allow)")(
      "timeout", po::value<double>()->default_value(120.0), "longest wait for discovery or an estimate (s)")(
      "no-record", po::bool_switch(), "do not record the mission's topics into DIR/mission.mcap")(
      "no-render", po::bool_switch(), "do not render the bag into DIR/<vehicle>/*.png")(
      "live", po::value<int>(), "serve the mission live to Foxglove on this port (a bridge process); --rate then defaults to 10")(
      "live-bind", po::value<std::string>()->default_value("0.0.0.0"), "address the live bridge listens on")(
      "live-wait-clients", po::value<int>()->default_value(0),
      "the mission starts once N clients subscribed to the topics, and they miss nothing")(
      "quiet,q", po::bool_switch(), "no table");
  po::positional_options_description pos;
  pos.add("mission", 1);
  auto p = parse_options(argc, argv, "sbnav run MISSION.yaml [--seed N] [--out DIR] [--rate R]", desc, pos,
                         "Starts the simulator and one estimator process per vehicle and world through\n"
                         "the launcher, runs the mission over DDS, stops them, and writes DIR/summary.json\n"
                         "(as sbnav sim, plus messages per topic and the processes), DIR/estimates.csv and\n"
                         "DIR/mission.mcap, a bag of every topic recorded by a recorder process.\n"
                         "Exit status: 0 ok, 1 failure or lost messages, 2 bad usage or invalid mission.");
  if (p.exit_status) return *p.exit_status;
  const fs::path mission_path = fs::absolute(paths::resolve_input(p.vm["mission"].as<std::string>()));
  const auto loaded = load_mission_arg(mission_path.string());
  if (!loaded) return 2;
  const sim::Mission& m = *loaded;
  const std::uint64_t seed = p.vm.count("seed") ? p.vm["seed"].as<std::uint64_t>() : m.seed;
  const fs::path out = fs::absolute(p.vm.count("out") ? p.vm["out"].as<std::string>() : "out/" + m.name + "-run");
  const int live_port = p.vm.count("live") ? p.vm["live"].as<int>() : -1;
  const int wait_clients = p.vm["live-wait-clients"].as<int>();
  // Live, a person watches: 10 x real time unless asked otherwise.
  const double rate = live_port >= 0 && p.vm["rate"].defaulted() ? 10.0 : p.vm["rate"].as<double>();
  const double timeout = p.vm["timeout"].as<double>();
  if (rate < 0.0 || !(timeout > 0.0)) {
    std::cerr << "sbnav run: --rate must be >= 0 and --timeout > 0\n";
    return 2;
  }
  if (p.vm.count("live") && (live_port < 0 || live_port > 65535)) {
    std::cerr << "sbnav run: --live takes a TCP port (0-65535)\n";
    return 2;
  }
  if (wait_clients < 0 || (wait_clients > 0 && live_port < 0)) {
    std::cerr << "sbnav run: --live-wait-clients needs --live PORT and N >= 0\n";
    return 2;
  }
  if (live_port > 0) {
    // Before any process starts: a taken port fails the run here, with the reason.
    if (const std::string why = live_port_problem(p.vm["live-bind"].as<std::string>(), live_port); !why.empty()) {
      std::cerr << "sbnav run: --live " << live_port << ": " << why << "\n";
      return 1;
    }
  }
  // A bridge that waits for its clients is one more reader every writer waits for.
  const int bridge_readers = wait_clients > 0 ? 1 : 0;
  try {
    runtime::dds::dds_log_level();  // every process would fail on it: say so once, before any starts
  } catch (const runtime::dds::DdsError& e) {
    std::cerr << "sbnav run: " << e.what() << "\n";
    return 2;
  }
  const bool record = !p.vm["no-record"].as<bool>();
  // The folder shows the results (summary.json, estimates.csv, mission.mcap, the images,
  // logs/); the processes' machinery (parameter files, stats, checkpoints, journals) goes in
  // internal/, emptied first so that nothing of an earlier run is taken for this one's.
  const fs::path internal = out / "internal";
  fs::create_directories(out / "logs");
  fs::remove_all(internal);
  fs::create_directories(internal / "params");
  for (const auto& f : fs::directory_iterator(out)) {
    const std::string n = f.path().filename().string();
    const bool old_bag = n.rfind("mission.", 0) == 0 && f.path().extension() == ".mcap";
    // Also what runs before the internal/ folder left at the top.
    if (n.rfind("stats-", 0) == 0 || n.rfind("checkpoint-", 0) == 0 || n.rfind("journal-", 0) == 0 || old_bag ||
        n == "bound.json")
      fs::remove(f.path());
  }
  if (fs::is_directory(out / "params")) {  // where those runs kept the parameter files
    for (const auto& f : fs::directory_iterator(out / "params")) {
      const std::string n = f.path().filename().string();
      if (n == "sim.yaml" || n == "recorder.yaml" || n.rfind("estimator_", 0) == 0) fs::remove(f.path());
    }
    if (fs::is_empty(out / "params")) fs::remove(out / "params");
  }

  runtime::launch::LaunchSpec spec;
  spec.name = m.name;
  spec.grace_s = 10.0;
  spec.unique_participant_ids = true;
  // A domain of its own, so that concurrent runs (tests, CI) never see each other.
  const char* dom = std::getenv("SBNAV_DOMAIN");
  spec.env["SBNAV_DOMAIN"] = dom && *dom ? dom : std::to_string(1 + ::getpid() % 200);
  runtime::launch::ProcessSpec sim_proc;
  sim_proc.name = "sim";
  sim_proc.role = runtime::launch::Role::kMain;
  // A killed simulator comes back, replays the mission silently up to the end of its journal
  // (the estimators' answers it had received) and goes on from there.
  sim_proc.restart.max_restarts = 3;
  sim_proc.restart.backoff_s = 0.2;
  sim_proc.restart.backoff_max_s = 1.0;
  sim_proc.output = runtime::launch::Output::kFile;
  sim_proc.output_path = (out / "logs" / "sim.log").string();
  write_yaml(internal / "params" / "sim.yaml",
             {{"mission", quoted(mission_path.string())}, {"seed", std::to_string(seed)},
              {"out", quoted(out.string())}, {"stats_file", quoted((internal / "stats-sim.json").string())},
              {"rate", std::to_string(rate)},
              {"timeout_s", std::to_string(timeout)}, {"journal_dir", quoted(internal.string())},
              // With a recorder: it reads every sensor topic too, and the truth, GNSS and
              // health topics must wait for it.
              {"readers", std::to_string((record ? 2 : 1) + bridge_readers)},
              {"recorders", std::to_string((record ? 1 : 0) + bridge_readers)}});
  sim_proc.command = {"sbnav", "component", "sim", "--params", (internal / "params" / "sim.yaml").string()};
  spec.processes.push_back(sim_proc);
  for (const auto& plan : sim::plan_worlds(m)) {
    const std::string ns = m.world_mode == sim::WorldMode::kShared ? "" : plan.name;
    for (const auto& a : m.auvs) {
      runtime::launch::ProcessSpec e;
      e.name = "estimator_" + (ns.empty() ? "" : ns + "_") + a.name;
      e.role = runtime::launch::Role::kService;
      // A killed estimator comes back and resumes from its checkpoint (the last instant it
      // published); the simulator skips the instants it missed and reports them as a gap.
      e.restart.max_restarts = 3;
      e.restart.backoff_s = 0.2;
      e.restart.backoff_max_s = 1.0;
      e.output = runtime::launch::Output::kFile;
      e.output_path = (out / "logs" / (e.name + ".log")).string();
      const fs::path params = internal / "params" / (e.name + ".yaml");
      // The estimator reads its vehicle's estimators file, not the mission.
      const fs::path estimators = internal / "params" / (e.name + "-estimators.yaml");
      std::ofstream(estimators) << sim::vehicle_estimators_yaml(m, sim::vehicle_estimators(m, a, seed, plan.enabled));
      write_yaml(params, {{"estimators", quoted(estimators.string())}, {"vehicle", quoted(a.name)}, {"ns", quoted(ns)},
                          {"stats_file", quoted((internal / ("stats-" + e.name + ".json")).string())},
                          {"nav_readers", std::to_string(bridge_readers > 0 ? (record ? 3 : 2) : (record ? 2 : 0))},
                          {"health_readers", std::to_string((record ? 1 : 0) + bridge_readers)},
                          {"match_timeout_s", std::to_string(timeout)},
                          {"checkpoint_file", quoted((internal / ("checkpoint-" + e.name + ".json")).string())}});
      e.command = {"sbnav", "component", "estimator", "--params", params.string()};
      spec.processes.push_back(e);
    }
  }
  if (record) {
    // Stopped after everything else (stop stage 1), so it receives everybody's last samples.
    runtime::launch::ProcessSpec r;
    r.name = "recorder";
    r.role = runtime::launch::Role::kService;
    // A killed recorder comes back and continues in mission.1.mcap; the cut file is recovered
    // below and what went unrecorded while it was away is reported.
    r.restart.max_restarts = 3;
    r.restart.backoff_s = 0.2;
    r.restart.backoff_max_s = 1.0;
    r.stop_stage = 1;
    r.output = runtime::launch::Output::kFile;
    r.output_path = (out / "logs" / "recorder.log").string();
    write_yaml(internal / "params" / "recorder.yaml",
               {{"output", quoted((out / "mission.mcap").string())}, {"mission", quoted(mission_path.string())},
                {"seed", quoted(std::to_string(seed))},
                // Mission-time stamps: the bag's log times follow them (a 6 h mission spans 6 h).
                {"clock", "mission"},
                // The simulator writes it at its end; the recorder stores it in the bag at close.
                {"bound_file", quoted((out / "bound.json").string())},
                {"health_readers", std::to_string(1 + bridge_readers)},
                {"stats_file", quoted((internal / "stats-recorder.json").string())}});
    r.command = {"sbnav", "component", "recorder", "--params", (internal / "params" / "recorder.yaml").string()};
    spec.processes.push_back(r);
  }
  if (live_port >= 0) {
    // Stopped after the recorder (stage 2), so that its clients get every message the bag has,
    // the recorder's last Health included.
    runtime::launch::ProcessSpec b;
    b.name = "bridge";
    b.role = runtime::launch::Role::kService;
    b.stop_stage = 2;
    b.output = runtime::launch::Output::kFile;
    b.output_path = (out / "logs" / "bridge.log").string();
    write_yaml(internal / "params" / "bridge.yaml",
               {{"port", std::to_string(live_port)}, {"bind", quoted(p.vm["live-bind"].as<std::string>())},
                {"wait_clients", std::to_string(wait_clients)},
                {"datum_lat_deg", number_text(m.datum.lat_deg)}, {"datum_lon_deg", number_text(m.datum.lon_deg)},
                {"datum_alt_m", number_text(m.datum.alt_m)},
                {"health_readers", std::to_string((record ? 1 : 0) + bridge_readers)},
                {"match_timeout_s", std::to_string(timeout)},
                {"stats_file", quoted((internal / "stats-bridge.json").string())}});
    b.command = {"sbnav", "component", "bridge", "--params", (internal / "params" / "bridge.yaml").string()};
    spec.processes.push_back(b);
    std::cerr << "sbnav run: live on ws://" << p.vm["live-bind"].as<std::string>() << ":" << live_port
              << " (Foxglove: open connection, Foxglove WebSocket), rate " << rate << " x real time"
              << (wait_clients > 0 ? ", waiting for " + std::to_string(wait_clients) + " client(s)" : std::string()) << "\n";
  }
  std::ofstream launch_log(out / "logs" / "launch.log");
  runtime::launch::SupervisorOptions opts;
  opts.log = &launch_log;
  runtime::launch::Supervisor sup(spec, opts);
  const runtime::launch::LaunchReport rep = sup.run();
  if (!rep.ok()) {
    std::cerr << "sbnav run: " << rep.message << "\n" << rep.table() << "logs in " << (out / "logs").string() << "\n";
    return rep.exit_status() == 0 ? 1 : rep.exit_status();
  }
  // Merge the processes' message counters into summary.json.
  nlohmann::json summary = read_json(out / "summary.json");
  nlohmann::json published = nlohmann::json::object(), received = nlohmann::json::object();
  nlohmann::json recorder_stats;
  std::map<std::string, nlohmann::json> received_by_process;  // from stats-<process>.json
  nlohmann::json sim_resumed = nlohmann::json::array();
  std::map<std::string, nlohmann::json> input_repeats;  // estimators: repeats dropped, re-sent
  for (const auto& f : fs::directory_iterator(internal)) {
    const std::string n = f.path().filename().string();
    if (n.rfind("stats-", 0) != 0) continue;
    const auto s = read_json(f.path());
    const std::string proc = f.path().stem().string().substr(6);
    received_by_process[proc] = s.value("received", nlohmann::json::object());
    if (s.contains("inputs_repeated"))
      input_repeats[proc] = {{"inputs_repeated", s["inputs_repeated"]}, {"republished", s.value("republished", 0)}};
    // Several processes publish on one topic (health): their counts add up.
    for (const auto& [t, v] : s["published"].items())
      published[t] = published.value(t, std::uint64_t{0}) + v.get<std::uint64_t>();
    for (const auto& [t, v] : s["received"].items())
      received[t] = received.value(t, std::uint64_t{0}) + v.get<std::uint64_t>();
    if (s.value("component", "") == "recorder") recorder_stats = s;
    if (s.value("component", "") == "bridge") summary["live"] = s.value("bridge", nlohmann::json::object());
    if (s.value("component", "") == "sim") {
      summary["gaps"] = s.value("gaps", nlohmann::json::array());
      sim_resumed = s.value("resumed", nlohmann::json::array());
    }
  }
  // What was recorded is read from the bags themselves: a recorder killed and restarted
  // leaves a cut file (recovered here, the original kept as <stem>.cut.mcap) and continues in
  // mission.1.mcap; only the last instance writes its stats file.
  nlohmann::json recorded = nlohmann::json::object();
  nlohmann::json bag_files = nlohmann::json::array();
  if (record) {
    std::vector<std::pair<int, fs::path>> files;
    for (const auto& f : fs::directory_iterator(out)) {
      const std::string n = f.path().filename().string();
      if (n == "mission.mcap") files.emplace_back(0, f.path());
      std::smatch k;
      if (std::regex_match(n, k, std::regex("mission\\.([0-9]+)\\.mcap"))) files.emplace_back(std::stoi(k[1]), f.path());
    }
    std::sort(files.begin(), files.end());
    for (const auto& [k, path] : files) {
      nlohmann::json entry = {{"path", path.string()}, {"recovered", false}};
      std::unique_ptr<recorder::storage::Reader> reader;
      try {
        reader = recorder::mcap::open_mcap_reader(path.string());
      } catch (const recorder::storage::BagError& e) {
        const fs::path cut = path.parent_path() / (path.stem().string() + ".cut.mcap");
        fs::rename(path, cut);
        try {
          const auto r = recorder::mcap::recover(cut.string(), path.string());
          entry["recovered"] = true;
          entry["cut_file"] = cut.string();
          entry["recover"] = recorder::mcap::to_json(r);
          reader = recorder::mcap::open_mcap_reader(path.string());
        } catch (const recorder::storage::BagError& e2) {
          entry["error"] = std::string(e.what()) + "; recover: " + e2.what();
          bag_files.push_back(entry);
          continue;
        }
      }
      std::uint64_t n = 0;
      for (const auto& c : reader->channels()) {
        recorded[c.channel.topic] = recorded.value(c.channel.topic, std::uint64_t{0}) + c.message_count;
        n += c.message_count;
      }
      entry["messages"] = n;
      bag_files.push_back(entry);
    }
  }
  int recorder_restarts = 0, sim_restarts = 0;
  for (const auto& pr : rep.processes) {
    if (pr.name == "recorder") recorder_restarts = pr.restarts;
    if (pr.name == "sim") sim_restarts = pr.restarts;
  }
  // A restarted simulator published again what its dead predecessor had sent after the last
  // answer it journaled: the estimators dropped those repeats, the recorder has them twice.
  summary["simulator"] = {{"restarts", sim_restarts}, {"resumed", sim_resumed}};
  // An estimator that was killed and restarted missed what was published while it was away:
  // that is its gap (reported), not a transport loss. Its last instance's stats name its topics.
  std::set<std::string> gap_topics;
  for (const auto& pr : rep.processes) {
    if (pr.restarts == 0 || pr.name.rfind("estimator_", 0) != 0) continue;
    const auto it = received_by_process.find(pr.name);
    if (it == received_by_process.end()) continue;
    for (const auto& [t, v] : it->second.items()) gap_topics.insert(t);
  }
  // A restarted simulator counts only what its last instance received (its predecessors'
  // counts died with them; every answer they acted on is in its journal): not a loss.
  std::set<std::string> restarted_sim_topics;
  if (sim_restarts > 0)
    if (const auto it = received_by_process.find("sim"); it != received_by_process.end())
      for (const auto& [t, v] : it->second.items()) restarted_sim_topics.insert(t);
  nlohmann::json messages = nlohmann::json::object();
  std::uint64_t lost = 0, total = 0, unrecorded = 0, gap_messages = 0;
  for (const auto& [t, v] : published.items()) {
    nlohmann::json e;
    const auto pub = v.get<std::uint64_t>();
    e["published"] = pub;
    if (received.contains(t)) {
      e["received"] = received[t];
      const auto rec = received[t].get<std::uint64_t>();
      if (restarted_sim_topics.count(t)) {
        e["received_by_earlier_simulators"] = pub > rec ? pub - rec : 0;
      } else if (gap_topics.count(t)) {
        e["missed_by_restarted_reader"] = pub > rec ? pub - rec : 0;
        gap_messages += pub > rec ? pub - rec : 0;
      } else {
        lost += pub > rec ? pub - rec : 0;
      }
      total += pub;
    } else {
      e["received"] = nullptr;  // no reader but the recorder in this run (health, ground truth)
    }
    if (record) {
      const auto rec = recorded.value(t, std::uint64_t{0});
      e["recorded"] = rec;
      unrecorded += pub > rec ? pub - rec : 0;
      if (sim_restarts > 0 && rec > pub) e["repeated_after_restart"] = rec - pub;
    }
    messages[t] = e;
  }
  if (record) {
    std::uint64_t in_bags = 0;
    for (const auto& f : bag_files) in_bags += f.value("messages", std::uint64_t{0});
    summary["bag"] = {{"path", (out / "mission.mcap").string()},
                      {"files", bag_files},
                      {"messages", in_bags},
                      {"unrecorded", unrecorded},
                      {"recorder_restarts", recorder_restarts},
                      {"refused", recorder_stats.value("refused", nlohmann::json::object())}};
    if (recorder_restarts > 0) {
      // A recorder that died and was restarted leaves a gap: reported, the mission completes.
      // (The last instance's sequence holes count everything before it: not meaningful here.)
      summary["bag"]["recording_gap_messages"] = unrecorded;
    } else {
      summary["bag"]["lost_by_sequence"] = recorder_stats.value("lost", std::uint64_t{0});
      lost += unrecorded + recorder_stats.value("lost", std::uint64_t{0});
    }
  }
  summary["messages"] = messages;
  summary["messages_lost"] = lost;
  if (!summary.contains("gaps")) summary["gaps"] = nlohmann::json::array();
  summary["gap_messages"] = gap_messages;
  nlohmann::json procs = nlohmann::json::array();
  for (const auto& pr : rep.processes) {
    nlohmann::json e = {{"name", pr.name}, {"pids", pr.pids}, {"restarts", pr.restarts}, {"exit", pr.last.describe()}};
    if (!pr.shm_ports_held.empty()) e["shm_ports_held"] = pr.shm_ports_held;
    if (pr.state == runtime::launch::ProcessState::kNotStarted) e["not_started"] = pr.why;
    if (const auto it = input_repeats.find(pr.name); it != input_repeats.end()) e.update(it->second);
    procs.push_back(e);
  }
  summary["processes"] = procs;
  summary["launch_wall_s"] = rep.wall_s;
  if (record && !p.vm["no-render"].as<bool>()) {
    try {
      render_bag(summary["bag"]["path"].get<std::string>(), out.string(), render::Options{}, true);
      nlohmann::json files = nlohmann::json::array();
      for (const auto& a : m.auvs)
        for (const std::string f : {"trajectory.png", "errors.png"})
          if (fs::exists(out / a.name / f)) files.push_back((fs::path(a.name) / f).string());
      if (fs::exists(out / "overview.png")) files.push_back("overview.png");
      summary["images"] = files;
    } catch (const std::exception& e) {
      summary["images_error"] = e.what();
      std::cerr << "sbnav run: rendering failed: " << e.what() << "\n";
    }
  }
  std::ofstream(out / "summary.json") << summary.dump(2) << "\n";
  if (!p.vm["quiet"].as<bool>()) {
    std::printf("mission %s  seed %llu  over DDS in %zu processes, %.2f s\n", m.name.c_str(),
                static_cast<unsigned long long>(seed), rep.processes.size(), rep.wall_s);
    std::printf("%-10s %-11s %9s %9s %9s\n", "vehicle", "est", "rms_m", "max_m", "final_m");
    for (const auto& [v, ests] : summary["vehicles"].items())
      for (const auto& [e, s] : ests.items())
        std::printf("%-10s %-11s %9.2f %9.2f %9.2f\n", v.c_str(), e.c_str(), s["rms_m"].get<double>(),
                    s["max_m"].get<double>(), s["final_m"].get<double>());
    std::printf("messages: %llu published on read topics, %llu lost\n", static_cast<unsigned long long>(total),
                static_cast<unsigned long long>(lost));
    if (record)
      std::printf("recorded %llu messages into %s (%llu unrecorded)\n",
                  static_cast<unsigned long long>(summary["bag"]["messages"].get<std::uint64_t>()),
                  summary["bag"]["path"].get<std::string>().c_str(), static_cast<unsigned long long>(unrecorded));
    std::printf("wrote %s/summary.json\n", out.c_str());
  }
  return lost == 0 ? 0 : 1;
}

}  // namespace sbnav::cli
