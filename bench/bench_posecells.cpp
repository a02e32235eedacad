// Pose cell network step time on one core: one step is a template
// injection, the odometry and the network dynamics. Goals (issue 9) with one
// activity packet: 21x21x36 under 0.12 ms, 30x30x36 under 0.15 ms,
// 61x61x36 under 0.65 ms.
// Linked with benchmark::benchmark_main, so no BENCHMARK_MAIN here.

#include <benchmark/benchmark.h>

#include "slam/pose_cells.h"

namespace {

using ratvision::slam::FrameInput;
using ratvision::slam::PoseCellKernel;
using ratvision::slam::PoseCellNetwork;
using ratvision::slam::PoseCellOptions;

FrameInput frame(uint32_t f, uint32_t id, bool is_new, double vtrans, double vrot) {
  FrameInput in;
  in.frame = f;
  in.template_id = id;
  in.new_template = is_new;
  in.odo.vtrans = vtrans;
  in.odo.vrot = vrot;
  in.dt = 0.1;
  return in;
}

// Twenty templates learnt standing still (one place, one packet) or while
// moving a cell a frame (twenty places). Then each step recognises template
// 0 or 1 (one packet), or 0 or 9 (two places 9 cells apart: two packets, a
// loop closure), moving half a cell and turning 0.2 rad (1.15 theta cells),
// forwards and back on alternate steps so the packets stay where they are.
void BM_PoseCellStep(benchmark::State& state, int dim_xy, bool two_packets, PoseCellKernel kernel) {
  PoseCellOptions o;
  o.pc_dim_xy = dim_xy;
  PoseCellNetwork net(o, kernel);
  uint32_t f = 0;
  for (; f < 20; ++f) net.step(frame(f, f, true, two_packets ? 10.0 : 0.0, 0.0));
  auto step = [&] {
    const bool even = f % 2 == 0;
    const uint32_t id = even ? 0 : (two_packets ? 9 : 1);
    net.step(frame(f, id, false, even ? 5.0 : -5.0, even ? 2.0 : -2.0));
    ++f;
  };
  for (int i = 0; i < 100; ++i) step();  // settle
  for (auto _ : state) {
    step();
    benchmark::DoNotOptimize(net.pose());
  }
}

constexpr auto kAuto = PoseCellKernel::kAuto;
constexpr auto kPortable = PoseCellKernel::kPortable;
BENCHMARK_CAPTURE(BM_PoseCellStep, one_packet_21x21x36, 21, false, kAuto)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_PoseCellStep, one_packet_30x30x36, 30, false, kAuto)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_PoseCellStep, one_packet_61x61x36, 61, false, kAuto)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_PoseCellStep, one_packet_21x21x36_portable, 21, false, kPortable)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_PoseCellStep, one_packet_61x61x36_portable, 61, false, kPortable)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_PoseCellStep, two_packets_21x21x36, 21, true, kAuto)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_PoseCellStep, two_packets_61x61x36, 61, true, kAuto)->Unit(benchmark::kMicrosecond);

}  // namespace
