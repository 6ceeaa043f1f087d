// Writes sample images of synthetic scenes (and, given one, of an `sbnav sim` estimates.csv)
// for looking at: render_samples OUT_DIR [estimates.csv [mission name]].
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

#include "sbnav/render/render.hpp"
#include "synthetic.hpp"

namespace fs = std::filesystem;
using namespace sbnav::render;

namespace {

void render(const Scene& s, const Options& o, const fs::path& dir) {
  fs::create_directories(dir);
  const RenderResult r = render_scene(s, o, dir);
  for (const auto& f : r.files) std::cout << f.string() << "\n";
  for (const auto& w : r.warnings) std::cout << "  warning: " << w << "\n";
}

// estimates.csv of `sbnav sim`: t_s,vehicle,estimator,world,x_m,y_m,true_x_m,true_y_m,err_m,
// err_x_m,err_y_m,pxx_m2,pxy_m2,pyy_m2,n_eff. Truth from the rows of the first estimator.
Scene from_csv(const fs::path& path, const std::string& mission) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path.string());
  std::string line;
  std::getline(in, line);
  std::map<std::string, VehicleData> vehicles;
  std::map<std::string, std::string> truth_from;
  std::vector<std::string> order;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) f.push_back(cell);
    if (f.size() < 14) continue;
    const std::string& veh = f[1];
    const std::string& est = f[2];
    auto& v = vehicles[veh];
    if (v.vehicle.empty()) {
      v.vehicle = veh;
      order.push_back(veh);
      truth_from[veh] = est;
      v.truth = Series{"truth", {}};
    }
    TrackPoint p;
    p.stamp_ns = synth::ns(std::stod(f[0]));
    p.x_m = std::stod(f[4]);
    p.y_m = std::stod(f[5]);
    p.cov_xx_m2 = std::stod(f[11]);
    p.cov_xy_m2 = std::stod(f[12]);
    p.cov_yy_m2 = std::stod(f[13]);
    p.has_cov = true;
    Series* s = nullptr;
    for (auto& e : v.estimates) {
      if (e.name == est) s = &e;
    }
    if (!s) {
      v.estimates.push_back(Series{est, {}});
      s = &v.estimates.back();
    }
    s->pts.push_back(p);
    if (truth_from[veh] == est) {
      TrackPoint t;
      t.stamp_ns = p.stamp_ns;
      t.x_m = std::stod(f[6]);
      t.y_m = std::stod(f[7]);
      v.truth->pts.push_back(t);
    }
  }
  Scene s;
  s.mission_name = mission;
  for (const auto& n : order) s.vehicles.push_back(vehicles[n]);
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: render_samples OUT_DIR [estimates.csv [mission]]\n";
    return 2;
  }
  const fs::path out = argv[1];
  try {
    Options o;
    o.range_circles = 6;
    render(synth::circle_scene(), o, out / "circle");

    Scene paper = synth::circle_scene(synth::paper_config());
    render(paper, Options{}, out / "paper_like");

    // A sea trial: no truth, GNSS fixes at dive and surfacing.
    synth::Config sea;
    sea.mission = "sea_trial";
    sea.duration_s = 1800.0;
    Scene trial = synth::circle_scene(sea);
    auto& v = trial.vehicles[0];
    TrackPoint dive = v.truth->pts.front();
    TrackPoint surf = v.truth->pts.back();
    surf.x_m += 0.3;
    v.gnss_fixes = {dive, surf};
    v.truth.reset();
    render(trial, Options{}, out / "no_truth");

    // Three vehicles sharing a beacon.
    Scene multi;
    multi.mission_name = "multi_like";
    for (int i = 0; i < 3; ++i) {
      synth::Config c;
      c.vehicle = "auv" + std::to_string(i + 1);
      c.seed = static_cast<std::uint64_t>(10 + i);
      c.duration_s = 5400.0;
      sbnav::Rng rng(c.seed);
      VehicleData vd = synth::vehicle(c, rng);
      for (auto* s : {&*vd.truth, &vd.estimates[0], &vd.estimates[1], &vd.estimates[2]}) {
        for (auto& p : s->pts) p.y_m += 450.0 * i;
      }
      multi.vehicles.push_back(vd);
    }
    {
      synth::Config c;
      c.duration_s = 5400.0;
      multi.beacons.push_back(synth::beacon(c, "asv1"));
    }
    render(multi, Options{}, out / "multi");

    if (argc >= 3) {
      render(from_csv(argv[2], argc >= 4 ? argv[3] : "mission"), Options{}, out / "csv");
    }
  } catch (const std::exception& e) {
    std::cerr << "render_samples: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
