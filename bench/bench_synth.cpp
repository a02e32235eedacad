// Render speed of the synthetic world (frames per second on one core).
// Linked with benchmark::benchmark_main, so no BENCHMARK_MAIN here.

#include <benchmark/benchmark.h>

#include "datasets/synthetic_world.h"

namespace {

using ratvision::datasets::SyntheticWorld;
using ratvision::datasets::SynthOptions;

SynthOptions clean() {
  SynthOptions o;
  o.noise_sigma = 0.0;
  o.lap_gain = 1.0;
  return o;
}

SynthOptions shaky() {
  SynthOptions o;
  o.shake_px = 1.0;
  o.shake_roll_deg = 1.0;  // adds a warpAffine per frame
  return o;
}

SynthOptions large() {
  SynthOptions o;
  o.width = 640;
  o.height = 480;
  return o;
}

// One frame per iteration, walking through the run.
void BM_SynthRender(benchmark::State& state, SynthOptions options) {
  SyntheticWorld world(options);
  size_t frame = 0;
  for (auto _ : state) {
    cv::Mat image = world.render(frame);
    benchmark::DoNotOptimize(image.data);
    frame = (frame + 1) % world.size();
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK_CAPTURE(BM_SynthRender, defaults_320x240, SynthOptions{})->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_SynthRender, no_noise_no_gain, clean())->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_SynthRender, shake_and_roll, shaky())->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_SynthRender, defaults_640x480, large())->Unit(benchmark::kMicrosecond);

// The whole default run: build the world (map, textures, route), render every frame.
void BM_SynthDefaultRun(benchmark::State& state) {
  size_t frames = 0;
  for (auto _ : state) {
    SyntheticWorld world{SynthOptions{}};
    for (size_t i = 0; i < world.size(); ++i) {
      cv::Mat image = world.render(i);
      benchmark::DoNotOptimize(image.data);
    }
    frames += world.size();
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SynthDefaultRun)->Unit(benchmark::kMillisecond);

void BM_SynthBuildWorld(benchmark::State& state) {
  for (auto _ : state) {
    SyntheticWorld world{SynthOptions{}};
    benchmark::DoNotOptimize(world.size());
  }
}
BENCHMARK(BM_SynthBuildWorld)->Unit(benchmark::kMillisecond);

}  // namespace
