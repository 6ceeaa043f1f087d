// sbnav sweep: Monte Carlo over seeds and parameter grids, its shards and their merge
// (sbnav sweep plot: cmd_sweep_plot.cpp).

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

#include "commands.hpp"
#include "options.hpp"
#include "sbnav/common/version.hpp"
#include "sbnav/sim/grid.hpp"
#include "sbnav/sim/mission_loader.hpp"
#include "sbnav/sim/shard.hpp"
#include "sbnav/sim/sweep.hpp"

namespace sbnav::cli {
namespace {

namespace fs = std::filesystem;

std::string clock_text(double s) {
  if (!(s >= 0.0) || s > 1e7) return "?";
  const long t = static_cast<long>(s + 0.5);
  char b[32];
  if (t >= 3600)
    std::snprintf(b, sizeof b, "%ldh%02ldm", t / 3600, (t / 60) % 60);
  else if (t >= 60)
    std::snprintf(b, sizeof b, "%ldm%02lds", t / 60, t % 60);
  else
    std::snprintf(b, sizeof b, "%lds", t);
  return b;
}

/// Runs done / total and the time left, refreshed in place on stderr; silent when stderr is
/// not a terminal. The estimate is the mean time per finished run times the runs left.
class SweepProgressLine {
 public:
  explicit SweepProgressLine(bool wanted) : on_(wanted && isatty(2) == 1) {}
  void operator()(std::size_t done, std::size_t total) {
    if (!on_) return;
    const auto now = std::chrono::steady_clock::now();
    if (done < total && now - last_ < std::chrono::milliseconds(200)) return;
    last_ = now;
    const double elapsed = std::chrono::duration<double>(now - t0_).count();
    const double left = done == 0 ? -1.0 : elapsed / static_cast<double>(done) * static_cast<double>(total - done);
    char line[160];
    std::snprintf(line, sizeof line, "sweep: %zu/%zu runs  %s elapsed  ~%s left", done, total,
                  clock_text(elapsed).c_str(), clock_text(left).c_str());
    std::fprintf(stderr, "\r%-70s", line);
    if (done >= total) std::fprintf(stderr, "\r%70s\r", "");
    std::fflush(stderr);
  }

 private:
  bool on_;
  std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point last_{};
};

/// Writes `text` to `path` through a temporary file and a rename: a killed run leaves no half
/// file that a merge could take.
void write_file(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary);
    f << text;
    f.close();
    if (!f) throw std::runtime_error("cannot write " + tmp.string());
  }
  fs::rename(tmp, path);
}

void print_table(const nlohmann::json& j) {
  std::printf("%-10s %-11s %10s %10s %10s %10s\n", "vehicle", "est", "rms_med", "rms_p95",
              "final_med", "final_p95");
  for (const auto& point : j["points"]) {
    if (!point["assignments"].empty()) {
      std::string a;  // in the order of the --grid options
      for (const auto& axis : j["grid"]) {
        const std::string k = axis["key"].get<std::string>();
        a += (a.empty() ? "" : "  ") + k + "=" + point["assignments"][k].get<std::string>();
      }
      std::printf("[%zu] %s\n", point["index"].get<std::size_t>(), a.c_str());
    }
    for (const auto& [vehicle, ests] : point["stats"].items()) {
      for (const auto& [est, s] : ests.items()) {
        std::printf("%-10s %-11s %10.2f %10.2f %10.2f %10.2f\n", vehicle.c_str(), est.c_str(),
                    s["rms_m"]["median"].get<double>(), s["rms_m"]["p95"].get<double>(),
                    s["final_m"]["median"].get<double>(), s["final_m"]["p95"].get<double>());
      }
    }
  }
}

std::string point_text(const sim::GridPoint& p) {
  std::string s;
  for (const auto& [k, v] : p) s += (s.empty() ? "" : ", ") + k + "=" + v;
  return s;
}

int cmd_sweep_merge(int argc, char** argv) {
  po::options_description desc("options");
  desc.add_options()("inputs", po::value<std::vector<std::string>>(),
                     "shard folders or shard files")(
      "out", po::value<std::string>()->required(), "output folder for sweep.json")(
      "quiet,q", po::bool_switch(), "no table");
  po::positional_options_description pos;
  pos.add("inputs", -1);
  auto p = parse_options(argc, argv, "sbnav sweep merge DIR... --out DIR", desc, pos,
                         "Merges the shard files (shard-K-of-N.json) in the folders into the sweep.json that one\n"
                         "unsharded sbnav sweep of the same study writes (wall_s: the sum of the shards').\n"
                         "Refuses shards of different missions, grids, seeds or code versions, and missing or\n"
                         "repeated shards. Exit status: 0 ok, 2 bad usage or shards that are not one study.");
  if (p.exit_status) return *p.exit_status;
  if (!p.vm.count("inputs")) {
    std::cerr << "sbnav sweep merge: no shard folders given\nusage: sbnav sweep merge DIR... --out DIR\n";
    return 2;
  }
  std::vector<std::pair<std::string, nlohmann::json>> shards;
  for (const auto& in : p.vm["inputs"].as<std::vector<std::string>>()) {
    std::vector<fs::path> files;
    std::error_code ec;
    if (fs::is_directory(in, ec)) {
      for (const auto& e : fs::directory_iterator(in)) {
        const std::string n = e.path().filename().string();
        if (e.is_regular_file() && n.rfind("shard-", 0) == 0 && n.size() > 5 && n.substr(n.size() - 5) == ".json")
          files.push_back(e.path());
      }
      if (files.empty()) {
        std::cerr << "sbnav sweep merge: " << in << ": no shard-K-of-N.json files in this folder\n";
        return 2;
      }
      std::sort(files.begin(), files.end());
    } else if (fs::is_regular_file(in, ec)) {
      files.push_back(in);
    } else {
      std::cerr << "sbnav sweep merge: " << in << ": no such folder or file\n";
      return 2;
    }
    for (const auto& f : files) {
      std::ifstream s(f, std::ios::binary);
      std::stringstream ss;
      ss << s.rdbuf();
      try {
        shards.emplace_back(f.string(), nlohmann::json::parse(ss.str()));
      } catch (const nlohmann::json::parse_error& e) {
        std::cerr << "sbnav sweep merge: " << f.string() << ": not a sweep shard file (not JSON: " << e.what() << ")\n";
        return 2;
      }
    }
  }
  sim::MergedStudy m;
  nlohmann::json j;
  try {
    m = sim::merge_shards(shards);
    j = sim::study_sweep_json(m.id, m.summaries, m.wall_s);
  } catch (const sim::ShardError& e) {
    std::cerr << "sbnav sweep merge: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "sbnav sweep merge: the shards' runs do not make a sweep: " << e.what() << "\n";
    return 2;
  }
  const std::string out = p.vm["out"].as<std::string>();
  fs::create_directories(out);
  write_file(fs::path(out) / "sweep.json", j.dump(2) + "\n");
  if (!p.vm["quiet"].as<bool>()) {
    std::printf("mission %s  %zu shards  %zu runs (%zu grid points x %zu seeds)\n", m.id.mission.c_str(),
                shards.size(), m.id.total_runs(), m.id.points(), m.id.seeds.size());
    print_table(j);
  }
  std::printf("wrote %s/sweep.json\n", out.c_str());
  return 0;
}

}  // namespace

int cmd_sweep(int argc, char** argv) {
  // The subcommand's argv[0] names it in usage errors ("sbnav sweep merge: ...").
  static char merge_name[] = "sweep merge", plot_name[] = "sweep plot";
  if (argc >= 2 && std::string(argv[1]) == "merge") {
    argv[1] = merge_name;
    return cmd_sweep_merge(argc - 1, argv + 1);
  }
  if (argc >= 2 && std::string(argv[1]) == "plot") {
    argv[1] = plot_name;
    return cmd_sweep_plot(argc - 1, argv + 1);
  }
  po::options_description desc("options");
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  desc.add_options()("mission", po::value<std::string>()->required(), "mission YAML file")(
      "runs", po::value<int>()->required(), "number of seeds (per grid point)")(
      "jobs,j", po::value<int>()->default_value(cores), "threads")(
      "first-seed", po::value<std::uint64_t>(), "first seed (default: the mission's)")(
      "grid", po::value<std::vector<std::string>>()->composing(),
      "KEY=V1,V2,...: a dotted path into the mission YAML (list entries by name or index) and its "
      "values; several --grid give every combination")(
      "shard", po::value<std::string>(), "K/N: run only the K-th of N parts of the study (1-based) "
      "and write DIR/shard-K-of-N.json")(
      "out", po::value<std::string>(), "output folder (default: out/<mission>-sweep)")(
      "check", po::bool_switch(), "load and check every grid point, print the study's size, run nothing")(
      "quiet,q", po::bool_switch(), "no table, no progress line");
  po::positional_options_description pos;
  pos.add("mission", 1);
  auto p = parse_options(
      argc, argv,
      "sbnav sweep MISSION.yaml --runs N [--grid KEY=V1,V2,...]... [--shard K/N] [--jobs J] [--out DIR]\n"
      "       sbnav sweep merge DIR... --out DIR\n"
      "       sbnav sweep plot DIR/sweep.json --out DIR",
      desc, pos,
      "Runs seeds first..first+N-1 at every grid point, writes DIR/sweep.json (per-run summaries and,\n"
      "per grid point, vehicle and estimator, statistics with a 95 % confidence interval of the\n"
      "median) and prints median / p95 of RMS and final error. Every grid point is loaded and checked\n"
      "before anything runs. With --shard K/N it runs runs K-1, K-1+N, ... of the (grid point, seed)\n"
      "list and writes DIR/shard-K-of-N.json; sbnav sweep merge makes the sweep.json of the whole\n"
      "study from the shards. See docs/studies.md.\n"
      "Exit status: 0 ok, 1 failure, 2 bad usage, invalid mission or grid.");
  if (p.exit_status) return *p.exit_status;
  const int runs = p.vm["runs"].as<int>();
  const int jobs = p.vm["jobs"].as<int>();
  if (runs < 1 || jobs < 1) {
    std::cerr << "sbnav sweep: --runs and --jobs must be >= 1\n";
    return 2;
  }
  std::optional<sim::ShardSpec> shard;
  std::vector<sim::GridAxis> axes;
  try {
    if (p.vm.count("shard")) shard = sim::parse_shard_arg(p.vm["shard"].as<std::string>());
    if (p.vm.count("grid"))
      for (const auto& g : p.vm["grid"].as<std::vector<std::string>>()) axes.push_back(sim::parse_grid_arg(g));
  } catch (const std::runtime_error& e) {
    std::cerr << "sbnav sweep: " << e.what() << "\n";
    return 2;
  }
  const std::string path = p.vm["mission"].as<std::string>();
  std::string text;
  {
    std::ifstream f(path, std::ios::binary);
    if (!f) {
      std::cerr << "sbnav: invalid mission: " << path << ": cannot open mission file\n";
      return 2;
    }
    std::stringstream ss;
    ss << f.rdbuf();
    text = ss.str();
  }
  // Every grid point through the loader before anything runs: all bad points are reported.
  std::vector<sim::Mission> missions;
  try {
    sim::check_grid_keys(text, path, axes);
  } catch (const sim::GridError& e) {
    std::cerr << "sbnav sweep: " << e.what() << "\n";
    return 2;
  } catch (const sim::MissionError& e) {
    std::cerr << "sbnav: invalid mission: " << e.what() << "\n";
    return 2;
  }
  // Every point is loaded before anything runs, so the study's size is bounded first.
  constexpr std::size_t kMaxRuns = 10'000'000;
  std::size_t n_points = 1;
  for (const auto& a : axes) {
    n_points *= a.values.size();
    if (n_points > kMaxRuns) break;
  }
  if (n_points * static_cast<std::size_t>(runs) > kMaxRuns || n_points > kMaxRuns) {
    std::cerr << "sbnav sweep: " << (n_points > kMaxRuns ? std::string("more than 10000000") : std::to_string(n_points))
              << " grid points x " << runs << " seeds is more than " << kMaxRuns << " runs\n";
    return 2;
  }
  const auto points = sim::grid_points(axes);
  int bad = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    try {
      missions.push_back(sim::parse_mission_at(text, path, points[i]));
    } catch (const std::runtime_error& e) {
      ++bad;
      if (axes.empty())
        std::cerr << "sbnav: invalid mission: " << e.what() << "\n";
      else
        std::cerr << "sbnav sweep: grid point " << i << " (" << point_text(points[i]) << "): " << e.what() << "\n";
    }
  }
  if (bad) {
    if (!axes.empty())
      std::cerr << "sbnav sweep: " << bad << " of " << points.size() << " grid points invalid; nothing was run\n";
    return 2;
  }
  const sim::Mission& mission = missions.front();
  sim::StudyId id;
  id.mission = mission.name;
  id.mission_sha256 = sim::sha256_hex(text);
  id.grid = axes;
  const std::uint64_t first = p.vm.count("first-seed") ? p.vm["first-seed"].as<std::uint64_t>() : mission.seed;
  for (int i = 0; i < runs; ++i) id.seeds.push_back(first + static_cast<std::uint64_t>(i));
  id.code_version = version::full();
  id.code_commit = version::commit();
  id.code_dirty = version::dirty();
  const std::string out = p.vm.count("out") ? p.vm["out"].as<std::string>() : "out/" + mission.name + "-sweep";
  const bool quiet = p.vm["quiet"].as<bool>();

  if (p.vm["check"].as<bool>()) {
    std::printf("study %s ok: %zu grid points x %zu seeds = %zu runs", mission.name.c_str(), id.points(),
                id.seeds.size(), id.total_runs());
    if (shard) std::printf("; shard %zu/%zu has %zu", shard->k, shard->n, sim::shard_runs(id.total_runs(), *shard).size());
    std::printf("\n");
    return 0;
  }
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::size_t> todo;
  if (shard) {
    todo = sim::shard_runs(id.total_runs(), *shard);
  } else {
    for (std::size_t r = 0; r < id.total_runs(); ++r) todo.push_back(r);
  }
  SweepProgressLine progress(!quiet);
  const auto summaries = sim::run_study(id, missions, todo, jobs, std::ref(progress));
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  fs::create_directories(out);
  if (shard) {
    const fs::path file = fs::path(out) / sim::shard_file_name(*shard);
    write_file(file, sim::shard_json(id, *shard, todo, summaries, wall_s).dump(2) + "\n");
    std::printf("mission %s  shard %zu/%zu: %zu of %zu runs  %.2f s on %d threads\nwrote %s\n",
                mission.name.c_str(), shard->k, shard->n, todo.size(), id.total_runs(), wall_s, jobs,
                file.string().c_str());
    return 0;
  }
  const auto j = sim::study_sweep_json(id, summaries, wall_s);
  write_file(fs::path(out) / "sweep.json", j.dump(2) + "\n");
  std::printf("mission %s  %d seeds from %llu", mission.name.c_str(), runs, static_cast<unsigned long long>(first));
  if (!axes.empty()) std::printf(" at %zu grid points", points.size());
  std::printf("  %.2f s on %d threads\n", wall_s, jobs);
  if (!quiet) print_table(j);
  std::printf("wrote %s/sweep.json\n", out.c_str());
  return 0;
}

}  // namespace sbnav::cli
