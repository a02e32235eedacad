// Gabor complex-cell grid timing by stage, one core.
// Run: taskset -c 1 build/bench/bench_gabor
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "descriptors/gabor_grid.h"
#include "descriptors/preprocess.h"

#include "common/allocator.h"

// As the command line runs (common/allocator.h).
static const bool kHeapKept = (ratvision::keepLargeBuffersInHeap(), true);

namespace {

using ratvision::descriptors::GaborGrid;
using ratvision::descriptors::GaborGridOptions;

// A textured test frame: smooth blobs plus noise, so every stage does work.
cv::Mat frame(cv::Size size, int channels) {
  cv::Mat m(size, CV_8UC(channels));
  cv::RNG rng(7);
  rng.fill(m, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(m, m, cv::Size(0, 0), 4.0);
  cv::Mat noise(size, CV_8UC(channels));
  rng.fill(noise, cv::RNG::UNIFORM, 0, 40);
  return m + noise;
}

void computeAt(benchmark::State& state, cv::Size size, int channels) {
  cv::setNumThreads(1);
  const GaborGrid g{GaborGridOptions{}};
  const cv::Mat image = frame(size, channels);
  for (auto _ : state) benchmark::DoNotOptimize(g.computeDense(image));
}

void BM_Compute640x480Bgr(benchmark::State& s) { computeAt(s, {640, 480}, 3); }
void BM_Compute640x480Grey(benchmark::State& s) { computeAt(s, {640, 480}, 1); }
void BM_Compute64x48Grey(benchmark::State& s) { computeAt(s, {64, 48}, 1); }

void BM_ResizeOnly640x480Bgr(benchmark::State& state) {
  cv::setNumThreads(1);
  const cv::Mat image = frame({640, 480}, 3);
  for (auto _ : state)
    benchmark::DoNotOptimize(ratvision::descriptors::resizedGrey(image, {64, 48}));
}

void BM_FilterAndCompete(benchmark::State& state) {
  cv::setNumThreads(1);
  const GaborGrid g{GaborGridOptions{}};
  const cv::Mat1f input = g.normalisedInput(frame({64, 48}, 1));
  for (auto _ : state) benchmark::DoNotOptimize(g.competedResponses(input));
}

void BM_Pool(benchmark::State& state) {
  cv::setNumThreads(1);
  const GaborGrid g{GaborGridOptions{}};
  const auto r = g.competedResponses(g.normalisedInput(frame({64, 48}, 1)));
  for (auto _ : state) benchmark::DoNotOptimize(g.pool(r));
}

BENCHMARK(BM_Compute640x480Bgr)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Compute640x480Grey)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Compute64x48Grey)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ResizeOnly640x480Bgr)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FilterAndCompete)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Pool)->Unit(benchmark::kMicrosecond);

}  // namespace
