// sbnav render: trajectory and error images of a bag, like the paper's figures.

#include <chrono>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <regex>

#include "bag_scene.hpp"
#include "commands.hpp"
#include "options.hpp"
#include "sbnav/recorder/mcap/mcap.hpp"
#include "sbnav/render/render.hpp"

namespace sbnav::cli {
namespace fs = std::filesystem;

namespace {
void write_stats(const std::vector<render::SeriesStats>& stats, std::int64_t t0_ns, const std::string& path) {
  nlohmann::json j = nlohmann::json::array();
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  for (const auto& st : stats) {
    j.push_back({{"vehicle", st.vehicle}, {"series", st.series}, {"points", st.points},
                 {"compared", st.compared}, {"rms_m", num(st.rms_m)}, {"max_m", num(st.max_m)},
                 {"end_m", num(st.end_m)}, {"end_stamp_ns", st.end_stamp_ns + t0_ns},
                 {"inside_95_fraction", num(st.inside_95_fraction)}});
  }
  std::ofstream f(path);
  f << j.dump(2) << "\n";
  if (!f) throw render::RenderError(path + ": cannot write");
}
}  // namespace

int render_bag(const std::string& bag_path, const std::string& out_dir, const render::Options& opt,
               bool quiet) {
  return render_bags({bag_path}, out_dir, opt, quiet, "");
}

int render_bags(const std::vector<std::string>& bag_paths, const std::string& out_dir,
                const render::Options& opt, bool quiet, const std::string& stats_path) {
  const auto t0 = std::chrono::steady_clock::now();
  render::Scene scene;
  for (const auto& bag_path : bag_paths) {
    auto reader = recorder::mcap::open_mcap_reader(bag_path);
    render::Scene one = scene_from_bag(*reader, fs::path(bag_path).stem().string());
    if (bag_paths.size() == 1) scene = std::move(one);
    else merge_scene(scene, std::move(one));
  }
  const std::int64_t shift_ns = rebase_absolute_times(scene);
  const auto t1 = std::chrono::steady_clock::now();
  fs::create_directories(out_dir);
  const render::RenderResult r = render::render_scene(scene, opt, out_dir);
  const auto t2 = std::chrono::steady_clock::now();
  for (const auto& w : r.warnings) std::fprintf(stderr, "sbnav render: warning: %s\n", w.c_str());
  if (!stats_path.empty()) write_stats(r.stats, shift_ns, stats_path);
  if (!quiet) {
    for (const auto& n : r.notes) std::printf("sbnav render: %s\n", n.c_str());
    for (const auto& f : r.files) std::printf("wrote %s\n", f.c_str());
    std::printf("render: read %.3f s, drew %.3f s\n", std::chrono::duration<double>(t1 - t0).count(),
                std::chrono::duration<double>(t2 - t1).count());
  }
  return 0;
}

int cmd_render(int argc, char** argv) {
  po::options_description desc("options");
  desc.add_options()("file", po::value<std::vector<std::string>>()->required(), "MCAP bags")(
      "stats", po::value<std::string>()->default_value(""), "write each estimate's error statistics (JSON) to this file")(
      "out", po::value<std::string>()->required(), "output folder")(
      "size", po::value<std::string>()->default_value("1600x1200"), "image size WxH in pixels")(
      "vehicle", po::value<std::string>()->default_value(""), "only this vehicle")(
      "range-circles", po::value<int>()->default_value(0), "draw the range circles of N cycles")(
      "ellipse-interval", po::value<double>()->default_value(600.0), "95 % ellipses every S seconds (0: none)")(
      "quiet,q", po::bool_switch(), "no listing");
  po::positional_options_description pos;
  pos.add("file", -1);
  auto p = parse_options(argc, argv, "sbnav render FILE.mcap [MORE.mcap ...] --out DIR [--size WxH] [--vehicle V] [--stats F]", desc, pos,
                         "Writes DIR/<vehicle>/trajectory.png (true track or GNSS fixes, DR, EKF, PF, beacon\n"
                         "tracks, 95 % ellipses, scale bar, north arrow) and DIR/<vehicle>/errors.png\n"
                         "(horizontal, north and east errors with each filter's 3-sigma envelope),\n"
                         "DIR/<vehicle>/states.png when its estimators carry extra states (each bias,\n"
                         "current and scale against time with +/-3 sigma and its truth), and\n"
                         "DIR/overview.png for several vehicles. Without ground truth it draws what the bag\n"
                         "has and says so. Several bags of one mission (one per host: the simulator's\n"
                         "truth, the AUV's estimates, the ASV's fixes) are drawn together; UTC stamps are\n"
                         "shown from the first one. --stats: RMS, largest and end error of each estimate\n"
                         "against the truth. Exit status: 0 ok, 1 unreadable bag, 2 bad usage.");
  if (p.exit_status) return *p.exit_status;
  render::Options opt;
  std::smatch m;
  const std::string size = p.vm["size"].as<std::string>();
  if (!std::regex_match(size, m, std::regex("([0-9]{3,4})x([0-9]{3,4})"))) {
    std::cerr << "sbnav render: --size must be WxH, e.g. 1600x1200\n";
    return 2;
  }
  opt.width_px = std::stoi(m[1]);
  opt.height_px = std::stoi(m[2]);
  opt.vehicle = p.vm["vehicle"].as<std::string>();
  opt.range_circles = p.vm["range-circles"].as<int>();
  opt.ellipse_interval_s = p.vm["ellipse-interval"].as<double>();
  if (opt.range_circles < 0 || !(opt.ellipse_interval_s >= 0.0)) {
    std::cerr << "sbnav render: --range-circles and --ellipse-interval must be >= 0\n";
    return 2;
  }
  try {
    return render_bags(p.vm["file"].as<std::vector<std::string>>(), p.vm["out"].as<std::string>(), opt,
                       p.vm["quiet"].as<bool>(), p.vm["stats"].as<std::string>());
  } catch (const recorder::storage::BagError& e) {
    std::cerr << "sbnav render: " << e.what() << "\n";
    return 1;
  } catch (const render::RenderError& e) {
    std::cerr << "sbnav render: " << e.what() << "\n";
    return 2;
  }
}

}  // namespace sbnav::cli
