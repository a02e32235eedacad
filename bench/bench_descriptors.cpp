// Per-frame cost of each descriptor with its default options on one 640x480
// synthetic frame, one core (the goals are in docs/performance.md): the
// time of Descriptor::compute from the 8-bit BGR frame, including any
// resize; and the SAD baseline of the place-recognition literature on one
// 64x32 frame (a whole-image 64x32 template, patch normalisation radius 8,
// and the milford2012_seqslam preset). Run: taskset -c 1 build/bench/bench_descriptors
#include <benchmark/benchmark.h>

#include <opencv2/core/utility.hpp>

#include "datasets/synthetic_world.h"
#include "descriptors/descriptor.h"

#include "common/allocator.h"

// As the command line runs (common/allocator.h).
static const bool kHeapKept = (ratvision::keepLargeBuffersInHeap(), true);

namespace {
using namespace ratvision;

cv::Mat frame640() {
  datasets::SynthOptions o;
  o.width = 640;
  o.height = 480;
  return datasets::SyntheticWorld(o).render(100);
}

cv::Mat frame64x32() {
  datasets::SynthOptions o;
  o.width = 64;
  o.height = 32;
  return datasets::SyntheticWorld(o).render(100);
}

void describeFrame(benchmark::State& state, const cv::Mat& image, const std::string& name,
                   const Json& options) {
  cv::setNumThreads(1);
  const auto d = descriptors::Descriptor::create(name, options);
  for (auto _ : state) benchmark::DoNotOptimize(d->compute(image));
}

void describe(benchmark::State& state, const std::string& name, const Json& options) {
  describeFrame(state, frame640(), name, options);
}

void describe64x32(benchmark::State& state, const Json& options) {
  describeFrame(state, frame64x32(), "intensity_profile", options);
}

const Json kPatch8 = {{"template_x_size", 64}, {"template_y_size", 32}, {"vt_normalisation", 0},
                      {"vt_patch_normalisation", 8}, {"vt_shift_match", 0}};

}  // namespace

BENCHMARK_CAPTURE(describe, intensity_profile, std::string("intensity_profile"), Json::object())
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(describe, ft_profile, std::string("ft_profile"), Json::object())->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(describe, gabor_grid, std::string("gabor_grid"), Json::object())->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(describe, orb_500, std::string("orb"), Json{{"nfeatures", 500}})->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(describe64x32, patch8_64x32, kPatch8)->Unit(benchmark::kMicrosecond);
