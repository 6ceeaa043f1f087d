// sbnav bench: micro-benchmarks of the hot paths.

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>

#include "commands.hpp"
#include "options.hpp"
#include "sbnav/common/units.hpp"
#include "sbnav/estimator/particle_filter.hpp"

namespace sbnav::cli {
namespace {

/// Full PF cycles on one core: propagate, weight, N_eff, resample (forced every cycle).
int bench_pf(int argc, char** argv) {
  po::options_description desc("options");
  desc.add_options()("particles", po::value<int>()->default_value(10000), "number of particles")(
      "cycles", po::value<int>(), "cycles to time (default: about 10^8 particle-cycles)")(
      "json", po::bool_switch(), "print one JSON object");
  po::positional_options_description pos;
  auto p = parse_options(argc, argv, "sbnav bench pf --particles N [--cycles C] [--json]", desc,
                         pos, "Prints ns per particle per cycle.");
  if (p.exit_status) return *p.exit_status;
  const int n = p.vm["particles"].as<int>();
  if (n < 1 || n > 100'000'000) {
    std::cerr << "sbnav bench pf: --particles must be in [1, 1e8]\n";
    return 2;
  }
  int cycles = p.vm.count("cycles") ? p.vm["cycles"].as<int>()
                                    : std::max(3, static_cast<int>(1e8 / n));
  if (cycles < 1) {
    std::cerr << "sbnav bench pf: --cycles must be >= 1\n";
    return 2;
  }
  est::PfConfig cfg;
  cfg.particles = n;
  cfg.resample_threshold = 1e-12;  // resampling is forced below, once per cycle
  est::ParticleFilter pf(cfg, 12345);
  pf.init_disc({0.0, 0.0}, 50.0);
  est::Displacement d;
  d.d_m = {50.0, 0.0};
  d.cov_m2 << 0.3, 0.0, 0.0, 0.1;
  Eigen::Vector2d truth(0.0, 0.0);
  auto cycle = [&](int k) {
    truth += d.d_m;
    const double a = 0.35 * k;
    est::RangeObs obs;
    obs.beacon_m = {truth.x() + 500.0 * std::cos(a), truth.y() + 500.0 * std::sin(a), 1.0};
    obs.range_m = est::expected_range(truth, 500.0, obs.beacon_m);
    obs.sigma_m = 0.7;
    pf.predict(d);
    pf.correct(obs, 500.0);
    volatile double neff = pf.n_eff();
    (void)neff;
    pf.resample();
  };
  for (int k = 0; k < 2; ++k) cycle(k);  // warm-up: caches, page faults
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < cycles; ++k) cycle(k + 2);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double ns = 1e9 * s / (static_cast<double>(n) * cycles);
  if (p.vm["json"].as<bool>()) {
    std::printf("{\"particles\": %d, \"cycles\": %d, \"ns_per_particle_cycle\": %.3f}\n", n,
                cycles, ns);
  } else {
    std::printf("pf: %d particles, %d cycles, %.3f s: %.2f ns per particle per cycle\n", n,
                cycles, s, ns);
  }
  return 0;
}

}  // namespace

int cmd_bench(int argc, char** argv) {
  if (argc >= 2 && std::string(argv[1]) == "pf") return bench_pf(argc - 1, argv + 1);
  const bool help = argc >= 2 && (std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h");
  std::fprintf(help ? stdout : stderr,
               "usage: sbnav bench pf --particles N [--cycles C] [--json]\n\n"
               "benchmarks:\n  pf   full particle-filter cycles on one core\n");
  return help ? 0 : 2;
}

}  // namespace sbnav::cli
