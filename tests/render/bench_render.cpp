// Render time of a 6-hour mission (Google Benchmark; not a test, no timed assertion).
//   paper: truth 1 Hz, DR 10 Hz, EKF and PF every 10 s, a beacon at 1 Hz (~2.8e5 points)
//   heavy: every series at 10 Hz (4 x 216 001 points) and the beacon at 1 Hz
#include <benchmark/benchmark.h>
#include <unistd.h>

#include "sbnav/render/render.hpp"
#include "synthetic.hpp"

namespace fs = std::filesystem;
using namespace sbnav::render;

namespace {

Scene scene(bool heavy) {
  synth::Config c = synth::paper_config();
  if (heavy) {
    c.truth_period_s = 0.1;
    c.filter_period_s = 0.1;
  }
  Scene s = synth::circle_scene(c);
  s.beacons[0] = synth::beacon(c, "asv1", 1.0);
  return s;
}

void BM_draw(benchmark::State& state) {
  const Scene s = scene(state.range(0) != 0);
  for (auto _ : state) benchmark::DoNotOptimize(draw_scene(s, Options{}));
}

void BM_render_png(benchmark::State& state) {
  const Scene s = scene(state.range(0) != 0);
  std::string tmpl = (fs::temp_directory_path() / "sbnav_render_bench_XXXXXX").string();
  if (!mkdtemp(tmpl.data())) {
    state.SkipWithError("mkdtemp failed");
    return;
  }
  for (auto _ : state) benchmark::DoNotOptimize(render_scene(s, Options{}, tmpl));
  fs::remove_all(tmpl);
}

}  // namespace

BENCHMARK(BM_draw)->Arg(0)->Arg(1)->ArgNames({"heavy"})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_render_png)->Arg(0)->Arg(1)->ArgNames({"heavy"})->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
