// sbnav bench: micro-benchmarks of the hot paths.

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>

#include "commands.hpp"
#include "options.hpp"
#include "sbnav/common/units.hpp"
#include "sbnav/estimator/particle_filter.hpp"
#include "sbnav/runtime/dds/dds.hpp"

#include <sbnav/msg/DvlVelocityPubSubTypes.h>
#include <sys/wait.h>
#include <unistd.h>

#include <condition_variable>
#include <mutex>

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
  estimator::PfConfig cfg;
  cfg.particles = n;
  cfg.resample_threshold = 1e-12;  // resampling is forced below, once per cycle
  estimator::ParticleFilter pf(cfg, 12345);
  pf.init_disc({0.0, 0.0}, 50.0);
  estimator::Displacement d;
  d.d_m = {50.0, 0.0};
  d.cov_m2 << 0.3, 0.0, 0.0, 0.1;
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

/// The bare pub/sub ceiling: one writer process, one reader process, reliable DvlVelocity
/// samples with sbnav's QoS profiles, as fast as the reader accepts.
int bench_dds(int argc, char** argv) {
  po::options_description desc("options");
  desc.add_options()("messages", po::value<int>()->default_value(200000), "samples to send")(
      "json", po::bool_switch(), "print one JSON object");
  po::positional_options_description pos;
  auto p = parse_options(argc, argv, "sbnav bench dds [--messages N] [--json]", desc, pos,
                         "Two processes over Fast DDS (SHM): prints messages per second and losses.");
  if (p.exit_status) return *p.exit_status;
  const int n = p.vm["messages"].as<int>();
  if (n < 1) {
    std::cerr << "sbnav bench dds: --messages must be >= 1\n";
    return 2;
  }
  if (!std::getenv("SBNAV_DOMAIN")) setenv("SBNAV_DOMAIN", std::to_string(1 + getpid() % 200).c_str(), 1);
  const std::string topic = "rt/sbnav/bench/" + std::to_string(getpid()) + "/dvl";
  int pipefd[2];
  if (pipe(pipefd) != 0) return 1;
  const pid_t child = fork();
  if (child == 0) {  // reader process: no DDS state was created before the fork
    close(pipefd[0]);
    std::mutex m;
    std::condition_variable cv;
    long got = 0, out_of_order = 0;
    std::int64_t last = -1;
    {
      runtime::dds::Participant part("bench_reader");
      runtime::dds::Reader<msg::DvlVelocity, msg::DvlVelocityPubSubType> r(part, topic, [&](const msg::DvlVelocity& d) {
        std::lock_guard<std::mutex> lock(m);
        if (d.stamp_ns() <= last) ++out_of_order;
        last = d.stamp_ns();
        if (++got == n) cv.notify_all();
      });
      std::unique_lock<std::mutex> lock(m);
      cv.wait_for(lock, std::chrono::seconds(600), [&] { return got == n; });
    }
    const long result[2] = {got, out_of_order};
    const ssize_t w = write(pipefd[1], result, sizeof result);
    _exit(w == sizeof result ? 0 : 1);
  }
  close(pipefd[1]);
  double s = 0.0;
  {
    runtime::dds::Participant part("bench_writer");
    runtime::dds::Writer<msg::DvlVelocity, msg::DvlVelocityPubSubType> w(part, topic);
    if (!w.wait_for_readers(1, std::chrono::seconds(30))) {
      kill(child, SIGKILL);
      waitpid(child, nullptr, 0);
      std::cerr << "sbnav bench dds: reader not discovered\n";
      return 1;
    }
    msg::DvlVelocity d;
    d.valid(true);
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < n; ++i) {
      d.stamp_ns(i);
      d.vx_mps(1.0 + 1e-6 * i);
      w.write(d);
    }
    long result[2] = {0, 0};
    const ssize_t r = read(pipefd[0], result, sizeof result);
    s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    int status = 0;
    waitpid(child, &status, 0);
    if (r != sizeof result) {
      std::cerr << "sbnav bench dds: reader failed\n";
      return 1;
    }
    const long lost = n - result[0];
    if (p.vm["json"].as<bool>()) {
      std::printf("{\"messages\": %d, \"seconds\": %.4f, \"messages_per_s\": %.0f, \"lost\": %ld, \"out_of_order\": %ld}\n",
                  n, s, n / s, lost, result[1]);
    } else {
      std::printf("dds: %d samples writer -> reader process in %.3f s: %.0f msg/s, %ld lost, %ld out of order\n",
                  n, s, n / s, lost, result[1]);
    }
    return lost == 0 ? 0 : 1;
  }
}

}  // namespace

int cmd_bench(int argc, char** argv) {
  if (argc >= 2 && std::string(argv[1]) == "pf") return bench_pf(argc - 1, argv + 1);
  if (argc >= 2 && std::string(argv[1]) == "pf_aug") return bench_pf_aug(argc - 1, argv + 1);
  if (argc >= 2 && std::string(argv[1]) == "dds") return bench_dds(argc - 1, argv + 1);
  if (argc >= 2 && std::string(argv[1]) == "record") return bench_record(argc - 1, argv + 1);
  if (argc >= 2 && std::string(argv[1]) == "bridge") return bench_bridge(argc - 1, argv + 1);
  const bool help = argc >= 2 && (std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h");
  std::fprintf(help ? stdout : stderr,
               "usage: sbnav bench pf --particles N [--cycles C] [--json]\n"
               "       sbnav bench pf_aug --particles N [--cycles C] [--states LIST] [--json]\n"
               "       sbnav bench dds [--messages N] [--json]\n"
               "       sbnav bench record [--messages N] [--size BYTES] [--json]\n"
               "       sbnav bench bridge [--messages N] [--size BYTES] [--clients K...] [--json]\n\n"
               "benchmarks:\n  pf   full particle-filter cycles on one core\n"
               "  pf_aug  the same for the augmented-state particle filter (biases as states)\n"
               "  dds  bare reliable pub/sub between two processes (the ceiling of sbnav run)\n"
               "  record  recorder into MCAP against the bare pub/sub ceiling, same samples\n"
               "  bridge  DDS -> live bridge -> K WebSocket clients against the bare pub/sub ceiling\n");
  return help ? 0 : 2;
}

}  // namespace sbnav::cli
