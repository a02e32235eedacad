// Per-frame cost of each descriptor with its default options on one 640x480
// synthetic frame, one core (the goals are in docs/performance.md): the
// time of Descriptor::compute from the 8-bit BGR frame, including any
// resize. Run: taskset -c 1 build/bench/bench_descriptors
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

void describe(benchmark::State& state, const std::string& name, const Json& options) {
  cv::setNumThreads(1);
  const cv::Mat image = frame640();
  const auto d = descriptors::Descriptor::create(name, options);
  for (auto _ : state) benchmark::DoNotOptimize(d->compute(image));
}

}  // namespace

BENCHMARK_CAPTURE(describe, intensity_profile, std::string("intensity_profile"), Json::object())
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(describe, ft_profile, std::string("ft_profile"), Json::object())->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(describe, gabor_grid, std::string("gabor_grid"), Json::object())->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(describe, orb_500, std::string("orb"), Json{{"nfeatures", 500}})->Unit(benchmark::kMillisecond);
