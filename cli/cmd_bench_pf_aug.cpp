// sbnav bench pf_aug: full cycles of the augmented particle filter (src/pf_aug.cpp) on one core.

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <iostream>

#include "commands.hpp"
#include "options.hpp"
#include "sbnav/common/units.hpp"
#include "sbnav/estimator/pf_aug.hpp"

namespace sbnav::cli {

/// Propagate (each particle with its own biases), weight, N_eff, resample with the shrunk
/// kernel (forced every cycle): the cost of one ranging cycle of the 6 h paper mission, with
/// its 50 s steps, ranges from a beacon orbiting at 500 m and the true sensor sigmas.
int bench_pf_aug(int argc, char** argv) {
  po::options_description desc("options");
  desc.add_options()("particles", po::value<int>()->default_value(10000), "number of particles")(
      "cycles", po::value<int>(), "cycles to time (default: about 10^8 particle-cycles)")(
      "states", po::value<std::string>()->default_value("speed,heading"),
      "extra states: a comma list of speed, scale, heading, current, range")(
      "json", po::bool_switch(), "print one JSON object");
  po::positional_options_description pos;
  auto p = parse_options(argc, argv,
                         "sbnav bench pf_aug --particles N [--cycles C] [--states LIST] [--json]",
                         desc, pos, "Prints ns per particle per cycle.");
  if (p.exit_status) return *p.exit_status;
  const int n = p.vm["particles"].as<int>();
  if (n < 1 || n > 100'000'000) {
    std::cerr << "sbnav bench pf_aug: --particles must be in [1, 1e8]\n";
    return 2;
  }
  const int cycles = p.vm.count("cycles") ? p.vm["cycles"].as<int>()
                                          : std::max(3, static_cast<int>(1e8 / n));
  if (cycles < 1) {
    std::cerr << "sbnav bench pf_aug: --cycles must be >= 1\n";
    return 2;
  }
  estimator::AugModelConfig mc;
  const std::string states = p.vm["states"].as<std::string>();
  std::size_t at = 0;
  while (at <= states.size()) {
    const std::size_t comma = std::min(states.find(',', at), states.size());
    const std::string s = states.substr(at, comma - at);
    if (s == "speed") mc.speed_bias = {true, 0.0, 0.01, 0.0};
    else if (s == "scale") mc.speed_scale = {true, 0.0, 0.01, 0.0};
    else if (s == "heading") mc.heading_bias = {true, 0.0, deg_to_rad(0.1), 0.0};
    else if (s == "current") mc.current = {true, 0.0, 0.1, 1e-4};
    else if (s == "range") mc.range_scale = {true, 1.0, 0.01, 0.0};
    else if (!s.empty()) {
      std::cerr << "sbnav bench pf_aug: unknown state '" << s << "'\n";
      return 2;
    }
    at = comma + 1;
  }
  const estimator::AugModel model(mc);
  estimator::DrErrorModel dr;
  dr.speed_bias_sigma_mps = 0.01;
  dr.heading_bias_sigma_rad = deg_to_rad(0.1);
  estimator::PfConfig cfg;
  cfg.particles = n;
  cfg.resample_threshold = 1e-12;  // resampling is forced below, once per cycle
  estimator::AugParticleFilter pf(cfg, model, dr, 12345);
  pf.init_disc({0.0, 0.0}, 2.0);
  // 50 s north at 1 m/s, 500 samples of 0.05 m/s and 0.5 deg white noise.
  estimator::Displacement d;
  d.dt_s = 50.0;
  d.water_dt_s = 50.0;  // water track throughout: a current state has its full cost
  d.d_m = {50.0, 0.0};
  d.jac_bias << 50.0, 0.0, 0.0, 50.0;
  d.white_m2 << 500 * 0.01 * 0.05 * 0.05, 0.0, 0.0, 500 * 0.01 * std::pow(deg_to_rad(0.5), 2);
  d.cov_m2 = d.white_m2;
  Eigen::Vector2d truth(0.0, 0.0);
  auto cycle = [&](int k) {
    truth += d.d_m;
    const double a = 0.35 * k;
    estimator::RangeObs obs;
    obs.beacon_m = {truth.x() + 500.0 * std::cos(a), truth.y() + 500.0 * std::sin(a), 1.0};
    obs.range_m = estimator::expected_range(truth, 500.0, obs.beacon_m);
    obs.sigma_m = 0.7;
    pf.predict(d);
    pf.correct(obs, 500.0);
    volatile double neff = pf.moments().n_eff;
    (void)neff;
    pf.resample();
  };
  for (int k = 0; k < 2; ++k) cycle(k);  // warm-up: caches, page faults
  // Wall time, as `bench pf`, and the process's CPU time, which the other processes on a
  // shared machine do not inflate.
  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();
  for (int k = 0; k < cycles; ++k) cycle(k + 2);
  const double cpu_s = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double ns = 1e9 * s / (static_cast<double>(n) * cycles);
  const double cpu_ns = 1e9 * cpu_s / (static_cast<double>(n) * cycles);
  if (p.vm["json"].as<bool>()) {
    std::printf("{\"particles\": %d, \"cycles\": %d, \"dim\": %d, \"ns_per_particle_cycle\": %.3f, "
                "\"cpu_ns_per_particle_cycle\": %.3f}\n",
                n, cycles, model.dim(), ns, cpu_ns);
  } else {
    std::printf("pf_aug: %d particles, %d states, %d cycles, %.3f s: %.2f ns per particle per cycle "
                "(CPU time %.2f)\n",
                n, model.dim(), cycles, s, ns, cpu_ns);
  }
  return 0;
}

}  // namespace sbnav::cli
