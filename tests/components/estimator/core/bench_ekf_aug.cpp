// Time per ranging cycle of `ekf_aug` (Google Benchmark): one predict over a 50 s DR interval
// (F P F^T + Q) and one range update (Joseph form), as the bank calls them, at the state sizes
// the missions use. ./build/bin/sbnav_ekf_aug_bench
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "sbnav/estimator/dead_reckoning.hpp"
#include "sbnav/estimator/ekf.hpp"
#include "sbnav/estimator/ekf_aug.hpp"

namespace {
using namespace sbnav::estimator;

constexpr double kDeg = 3.14159265358979323846 / 180.0;

DeadReckoner straight_dr() {
  DeadReckoner dr;
  for (int i = 0; i <= 501; ++i) dr.add({i * 100'000'000LL, 1.0, 0.01 * std::sin(0.1 * i), 500.0});
  return dr;
}

AugModelConfig states(int extras) {
  AugModelConfig c;
  if (extras >= 2) {
    c.speed_bias = {true, 0.0, 0.01, 0.0};
    c.heading_bias = {true, 0.0, 0.1 * kDeg, 0.0};
  }
  if (extras >= 3) c.range_scale = {true, 1.0, 0.01, 0.0};
  if (extras >= 6) {
    c.speed_scale = {true, 0.0, 0.01, 0.0};
    c.current = {true, 0.0, 0.3, 1e-4};
  }
  return c;
}

/// state.range(0): extra states (0: x, y only; 2: the paper_sim entry; 3: sound_speed; 6: all).
void BM_EkfAugCycle(benchmark::State& state) {
  const DeadReckoner dr = straight_dr();
  const Displacement d = dr.between(0, 50'000'000'000LL);
  EkfAug f(states(static_cast<int>(state.range(0))), DrErrorModel{}, 0.0);
  f.init({0.0, 0.0}, 1.0);
  RangeObs o;
  o.sigma_m = 0.7;
  int k = 0;
  for (auto _ : state) {
    f.predict(d);
    const double a = 0.35 * k++;
    o.beacon_m = {f.x()(0) + 500.0 * std::cos(a), f.x()(1) + 500.0 * std::sin(a), 1.0};
    o.range_m = 707.0;
    benchmark::DoNotOptimize(f.correct(o, 500.0));
  }
}
BENCHMARK(BM_EkfAugCycle)->Arg(0)->Arg(2)->Arg(3)->Arg(6);

/// The paper's 2-state EKF on the same inputs, for scale.
void BM_EkfCycle(benchmark::State& state) {
  const DeadReckoner dr = straight_dr();
  const Displacement d = dr.between(0, 50'000'000'000LL);
  Ekf f(EkfConfig{0.0});
  f.init({0.0, 0.0}, Eigen::Matrix2d::Identity());
  RangeObs o;
  o.sigma_m = 0.7;
  int k = 0;
  for (auto _ : state) {
    f.predict(d);
    const double a = 0.35 * k++;
    o.beacon_m = {f.x()(0) + 500.0 * std::cos(a), f.x()(1) + 500.0 * std::sin(a), 1.0};
    o.range_m = 707.0;
    benchmark::DoNotOptimize(f.correct(o, 500.0));
  }
}
BENCHMARK(BM_EkfCycle);

/// What the bank's estimate() adds on every output instant: the carried copy.
void BM_EkfAugCarry(benchmark::State& state) {
  const DeadReckoner dr = straight_dr();
  const Displacement d = dr.between(0, 10'000'000'000LL);
  EkfAug f(states(static_cast<int>(state.range(0))), DrErrorModel{}, 0.0);
  f.init({0.0, 0.0}, 1.0);
  for (auto _ : state) {
    AugVector x = f.x();
    AugMatrix p = f.p();
    f.predicted(d, x, p);
    benchmark::DoNotOptimize(p);
  }
}
BENCHMARK(BM_EkfAugCarry)->Arg(2)->Arg(6);

}  // namespace

BENCHMARK_MAIN();
