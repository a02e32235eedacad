// FT saliency profile variants on one 640x480 BGR frame, one core, by
// saliency resolution (the width cap saliency_max_width is lifted so the
// scale argument alone sets it). Run: taskset -c 1 build/bench/bench_ft
#include <benchmark/benchmark.h>

#include <cmath>

#include <opencv2/core.hpp>

#include "descriptors/ft_profile.h"

#include "common/allocator.h"

// As the command line runs (common/allocator.h).
static const bool kHeapKept = (ratvision::keepLargeBuffersInHeap(), true);

namespace {

using ratvision::descriptors::FtProfile;
using ratvision::descriptors::FtProfileOptions;

// A textured colour frame (smooth blobs plus noise), so no path is trivially fast.
cv::Mat3b frame() {
  cv::Mat3b img(480, 640);
  cv::RNG rng(1);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const double b = std::exp(-(std::pow(x - 300, 2) + std::pow(y - 200, 2)) / (2 * 80.0 * 80.0));
      img(y, x) = cv::Vec3b(cv::saturate_cast<uchar>(60 + 150 * b + rng.uniform(-20, 20)),
                            cv::saturate_cast<uchar>(90 + 0.2 * x + rng.uniform(-20, 20)),
                            cv::saturate_cast<uchar>(200 - 0.3 * y + rng.uniform(-20, 20)));
    }
  return img;
}

void run(benchmark::State& state, FtProfileOptions o) {
  cv::setNumThreads(1);
  const cv::Mat3b img = frame();
  const FtProfile d(o);
  for (auto _ : state) benchmark::DoNotOptimize(d.computeDense(img));
}

FtProfileOptions options(double scale, const char* band = "mean", const char* space = "lab") {
  FtProfileOptions o;
  o.profile.template_y_size = 1;
  o.profile.vt_normalisation = 0;
  o.saliency_scale = scale;
  o.saliency_max_width = 0;
  o.saliency_band = band;
  o.smooth_space = space;
  return o;
}

void BM_FtMeanLab(benchmark::State& s) { run(s, options(static_cast<double>(s.range(0)) / 100)); }
void BM_FtMeanRgb(benchmark::State& s) { run(s, options(static_cast<double>(s.range(0)) / 100, "mean", "rgb")); }
void BM_FtDogLab(benchmark::State& s) { run(s, options(static_cast<double>(s.range(0)) / 100, "dog")); }

}  // namespace

// Argument: saliency_scale in percent.
BENCHMARK(BM_FtMeanLab)->Arg(100)->Arg(50)->Arg(25)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FtMeanRgb)->Arg(100)->Arg(50)->Arg(25)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FtDogLab)->Arg(100)->Arg(50)->Arg(25)->Unit(benchmark::kMillisecond);
