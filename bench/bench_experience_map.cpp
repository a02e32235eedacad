// The experience map's cost per frame by the number of experiences (1k,
// 10k, 50k): the relaxation (exp_loops passes over every experience and
// link), the association of a frame with an experience, and the two
// together as one step() does them. The map is built on a route of laps:
// after the first lap every tenth place is recognised (a loop closure to
// its first-lap experience) and every other frame makes a new experience;
// the odometry drifts a little so that the links disagree. The back end is
// scripted (its pose is the place's position), so only the map is timed;
// bench_posecells and bench_cuf time the back ends.
// Run: taskset -c 1 build/bench/bench_experience_map --benchmark_repetitions=3
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <map>
#include <memory>
#include <numbers>
#include <utility>

#include "slam/experience_map.h"

namespace {

using ratvision::Json;
using ratvision::Pose2;
using ratvision::slam::Backend;
using ratvision::slam::ExperienceMap;
using ratvision::slam::ExperienceMapOptions;
using ratvision::slam::FrameInput;
using ratvision::slam::MapAction;
using ratvision::slam::MapStep;

constexpr uint32_t kLap = 250;        // places per lap, 1 m apart
constexpr uint32_t kRecognised = 10;  // every tenth place's view is recognised on later laps
constexpr size_t kMinGap = 50;
constexpr double kDt = 0.1;

// The pose the map associates by: the place's position in metres (one pose
// cell per metre), Euclidean distance.
class ScriptedBackend final : public Backend {
 public:
  Pose2 at;
  std::string name() const override { return "scripted"; }
  void step(const FrameInput&) override {}
  Pose2 pose() const override { return at; }
  double distance(const Pose2& a, const Pose2& b) const override {
    return std::hypot(a.x - b.x, a.y - b.y);
  }
  cv::Mat1b image() const override { return {}; }
  Json resolvedOptions() const override { return Json::object(); }
};

Pose2 place(uint32_t p) {
  const double radius = kLap / (2 * std::numbers::pi), a = 2 * std::numbers::pi * p / kLap;
  return {radius * std::cos(a), radius * std::sin(a), 0.0};
}

// Place p's view on the first lap is template p, so a recognised place links back to it.
FrameInput frameAt(uint32_t frame, uint32_t template_id) {
  FrameInput in;
  in.frame = frame;
  in.template_id = template_id;
  // 1 m per frame around the lap, turning 0.2% too fast (the drift relaxation corrects).
  in.odo = {1.0 / kDt, 1.002 * 2 * std::numbers::pi / kLap / kDt};
  in.dt = kDt;
  return in;
}

struct BuiltMap {
  std::unique_ptr<ExperienceMap> map;
  ScriptedBackend backend;
  size_t loop_closures = 0;
  double build_s = 0.0;  // wall time to build it
  uint32_t next_frame = 0;
  // The recognised place of the next timed frame: 0 and kRecognised in
  // turn, kept across runs so that no frame returns to the current view.
  uint32_t next_place = 0;

  // A frame that moves the map to the other recognised place's experience.
  MapStep associate() {
    backend.at = place(next_place);
    const auto s = map->step(frameAt(next_frame++, next_place), backend);
    next_place = next_place == 0 ? kRecognised : 0;
    return s;
  }
};

// Drives laps until the map holds n experiences, relaxing exp_loops passes
// per frame. The timed maps are built with 0 (relaxing every frame costs
// O(n^2) in all: 17 s at 10k on the project machine, so about 7 minutes at
// 50k) and then relaxed once with the default passes.
BuiltMap build(size_t n, int exp_loops) {
  const auto t0 = std::chrono::steady_clock::now();
  ExperienceMapOptions o;
  o.exp_loops = exp_loops;
  BuiltMap b;
  b.map = std::make_unique<ExperienceMap>(o, kMinGap);
  uint32_t next_template = kLap;
  for (uint32_t f = 0; b.map->experiences().size() < n; ++f) {
    const uint32_t p = f % kLap;
    const bool recognised = f >= kLap && p % kRecognised == 0;
    b.backend.at = place(p);
    const uint32_t tmpl = f < kLap ? p : recognised ? p : next_template++;
    b.loop_closures += b.map->step(frameAt(f, tmpl), b.backend).loop_closure;
    b.next_frame = f + 1;
  }
  if (exp_loops == 0) b.map->relax(ExperienceMapOptions{}.exp_loops);
  b.build_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return b;
}

// One map per size (and passes while building), built once for all benchmarks and repetitions.
BuiltMap& mapOf(size_t n, int exp_loops = 0) {
  static std::map<std::pair<size_t, int>, BuiltMap> maps;
  auto it = maps.find({n, exp_loops});
  if (it == maps.end()) it = maps.emplace(std::pair{n, exp_loops}, build(n, exp_loops)).first;
  return it->second;
}

void counters(benchmark::State& state, const BuiltMap& b) {
  state.counters["experiences"] = static_cast<double>(b.map->experiences().size());
  state.counters["links"] = static_cast<double>(b.map->links().size());
  state.counters["loop_closures"] = static_cast<double>(b.loop_closures);
  state.counters["build_s"] = b.build_s;
  // The links the association's duplicate check scans (from both recognised experiences).
  const auto& e = b.map->experiences();
  state.counters["checked_links"] =
      static_cast<double>(e[0].links_from.size() + e[kRecognised].links_from.size());
}

// exp_loops (10) relaxation passes over the whole map.
void BM_Relax(benchmark::State& state) {
  BuiltMap& b = mapOf(static_cast<size_t>(state.range(0)));
  const int loops = ExperienceMapOptions{}.exp_loops;
  for (auto _ : state) {
    b.map->relax(loops);
    benchmark::DoNotOptimize(b.map->experiences().data());
  }
  counters(state, b);
}

// The association of a recognised view, the case that searches: frames
// alternate between two recognised places, so each one moves the map to an
// existing experience over an existing link and the map does not grow.
void BM_Associate(benchmark::State& state) {
  BuiltMap& b = mapOf(static_cast<size_t>(state.range(0)));
  benchmark::IterationCount links = 0;
  for (auto _ : state) links += b.associate().action == MapAction::kLink;
  if (links != state.iterations())
    state.SkipWithError("a frame was not associated with an existing experience");
  counters(state, b);
}

// One frame as step() does it with the default exp_loops: association, then relaxation.
void BM_Step(benchmark::State& state) {
  BuiltMap& b = mapOf(static_cast<size_t>(state.range(0)));
  const int loops = ExperienceMapOptions{}.exp_loops;
  for (auto _ : state) {
    benchmark::DoNotOptimize(b.associate());
    b.map->relax(loops);
  }
  counters(state, b);
}

// The same frame on a map built as a run builds it, relaxed after every
// frame, through step() alone: a check that BM_Step times what a run does.
void BM_StepOfAMapRelaxedEveryFrame(benchmark::State& state) {
  BuiltMap& b = mapOf(static_cast<size_t>(state.range(0)), ExperienceMapOptions{}.exp_loops);
  for (auto _ : state) benchmark::DoNotOptimize(b.associate());
  counters(state, b);
}

// A whole route as `slam --replay` drives the map, relaxing exp_loops passes
// after every frame: a first lap of n places, each a new view (a chain of n
// experiences, whose links agree to rounding), then `laps` - 1 more laps
// seeing the same views again (the map follows the chain; the link that
// closes the loop disagrees by the 0.2% drift). Times the whole route per
// frame; counts the link evaluations relax() made, and what evaluating
// every link every pass would make.
void BM_Route(benchmark::State& state) {
  const auto n = static_cast<uint32_t>(state.range(0));
  const auto laps = static_cast<uint32_t>(state.range(1));
  uint64_t evaluations = 0, plain = 0;
  size_t experiences = 0;
  for (auto _ : state) {
    ExperienceMap map(ExperienceMapOptions{}, kMinGap);
    ScriptedBackend backend;
    const double radius = n / (2 * std::numbers::pi);
    plain = 0;
    for (uint32_t f = 0; f < n * laps; ++f) {
      const uint32_t p = f % n;
      const double a = 2 * std::numbers::pi * p / n;
      backend.at = {radius * std::cos(a), radius * std::sin(a), 0.0};
      FrameInput in;
      in.frame = f;
      in.template_id = p;
      in.odo = {1.0 / kDt, 1.002 * 2 * std::numbers::pi / n / kDt};
      in.dt = kDt;
      benchmark::DoNotOptimize(map.step(in, backend));
      plain += static_cast<uint64_t>(map.options().exp_loops) * map.links().size();
    }
    evaluations = map.linkEvaluations();
    experiences = map.experiences().size();
  }
  const double frames = static_cast<double>(n) * laps;
  state.counters["frames"] = frames;
  state.counters["experiences"] = static_cast<double>(experiences);
  state.counters["evals_per_frame"] = static_cast<double>(evaluations) / frames;
  state.counters["plain_evals_per_frame"] = static_cast<double>(plain) / frames;
  state.counters["ms_per_frame"] = benchmark::Counter(frames * 1e-3, benchmark::Counter::kIsIterationInvariantRate |
                                                                         benchmark::Counter::kInvert);
}

BENCHMARK(BM_Route)->Args({1000, 6})->Args({10000, 6})->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Relax)->Arg(1000)->Arg(10000)->Arg(50000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Associate)->Arg(1000)->Arg(10000)->Arg(50000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Step)->Arg(1000)->Arg(10000)->Arg(50000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_StepOfAMapRelaxedEveryFrame)->Arg(1000)->Arg(10000)->Unit(benchmark::kMicrosecond);

}  // namespace
