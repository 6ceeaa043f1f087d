// sbnav render: trajectory and error images of a bag, like the paper's figures.

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <regex>

#include "bag_scene.hpp"
#include "commands.hpp"
#include "options.hpp"
#include "sbnav/bag/mcap.hpp"
#include "sbnav/render/render.hpp"

namespace sbnav::cli {
namespace fs = std::filesystem;

int render_bag(const std::string& bag_path, const std::string& out_dir, const render::Options& opt,
               bool quiet) {
  const auto t0 = std::chrono::steady_clock::now();
  auto reader = bag::open_mcap_reader(bag_path);
  const render::Scene scene = scene_from_bag(*reader, fs::path(bag_path).stem().string());
  const auto t1 = std::chrono::steady_clock::now();
  fs::create_directories(out_dir);
  const render::RenderResult r = render::render_scene(scene, opt, out_dir);
  const auto t2 = std::chrono::steady_clock::now();
  for (const auto& w : r.warnings) std::fprintf(stderr, "sbnav render: warning: %s\n", w.c_str());
  if (!quiet) {
    for (const auto& f : r.files) std::printf("wrote %s\n", f.c_str());
    std::printf("render: read %.3f s, drew %.3f s\n", std::chrono::duration<double>(t1 - t0).count(),
                std::chrono::duration<double>(t2 - t1).count());
  }
  return 0;
}

int cmd_render(int argc, char** argv) {
  po::options_description desc("options");
  desc.add_options()("file", po::value<std::string>()->required(), "MCAP bag")(
      "out", po::value<std::string>()->required(), "output folder")(
      "size", po::value<std::string>()->default_value("1600x1200"), "image size WxH in pixels")(
      "vehicle", po::value<std::string>()->default_value(""), "only this vehicle")(
      "range-circles", po::value<int>()->default_value(0), "draw the range circles of N cycles")(
      "ellipse-interval", po::value<double>()->default_value(600.0), "95 % ellipses every S seconds (0: none)")(
      "quiet,q", po::bool_switch(), "no listing");
  po::positional_options_description pos;
  pos.add("file", 1);
  auto p = parse_options(argc, argv, "sbnav render FILE.mcap --out DIR [--size WxH] [--vehicle V]", desc, pos,
                         "Writes DIR/<vehicle>/trajectory.png (true track or GNSS fixes, DR, EKF, PF, beacon\n"
                         "tracks, 95 % ellipses, scale bar, north arrow) and DIR/<vehicle>/errors.png\n"
                         "(horizontal, north and east errors with each filter's 3-sigma envelope), and\n"
                         "DIR/overview.png for several vehicles. Without ground truth it draws what the bag\n"
                         "has and says so. Exit status: 0 ok, 1 unreadable bag, 2 bad usage.");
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
    return render_bag(p.vm["file"].as<std::string>(), p.vm["out"].as<std::string>(), opt, p.vm["quiet"].as<bool>());
  } catch (const bag::BagError& e) {
    std::cerr << "sbnav render: " << e.what() << "\n";
    return 1;
  } catch (const render::RenderError& e) {
    std::cerr << "sbnav render: " << e.what() << "\n";
    return 2;
  }
}

}  // namespace sbnav::cli
