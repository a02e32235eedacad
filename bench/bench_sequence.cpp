// The sequence stage (matching/sequence.h) against the plain reference of
// tests/matching/plain_sequence.h on the same matrix, in one run: N
// references x N queries of uniform noise with a planted path, two
// traversals, every method. `cells/s` counts the trajectory cells summed
// (queries x anchors x trajectories x cells per trajectory).
// Run: taskset -c 1 build/bench/bench_sequence
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "matching/sequence.h"
#include "tests/matching/plain_sequence.h"

namespace {

using ratvision::matching::SequenceMatcher;
using ratvision::matching::SequenceOptions;
using ratvision::matching::SequencePosing;
using ratvision::matching::testing::Columns;

const Columns& matrix(size_t n) {
  static std::vector<Columns> cache(8);
  static std::vector<size_t> sizes;
  for (size_t i = 0; i < sizes.size(); ++i)
    if (sizes[i] == n) return cache[i];
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Columns d(n, std::vector<double>(n));
  for (size_t j = 0; j < n; ++j)
    for (size_t i = 0; i < n; ++i) d[j][i] = u(rng) - (i == j ? 0.5 : 0.0);
  sizes.push_back(n);
  cache[sizes.size() - 1] = std::move(d);
  return cache[sizes.size() - 1];
}

const char* const kMethods[] = {"openseqslam", "traj", "cone", "hybrid"};

SequenceOptions optionsOf(int m) {
  SequenceOptions o;
  o.method = kMethods[m];
  if (m > 0) o.ds = 15;
  return o;
}

void setCounters(benchmark::State& state, const SequenceOptions& o, size_t n) {
  const auto shape = ratvision::matching::sequenceShape(o, false);
  const double cells = static_cast<double>(n) * static_cast<double>(n) *
                       static_cast<double>(shape.trajectories.size()) * static_cast<double>(shape.columns.size());
  state.counters["cells/s"] = benchmark::Counter(cells, benchmark::Counter::kIsIterationInvariantRate);
  state.SetLabel(o.method);
}

void BM_SequenceStage(benchmark::State& state) {
  const auto n = static_cast<size_t>(state.range(0));
  const SequenceOptions o = optionsOf(static_cast<int>(state.range(1)));
  const Columns& d = matrix(n);
  for (auto _ : state) {
    SequenceMatcher m(o, SequencePosing{n, n, false, 0}, 25);
    for (const auto& c : d) m.addColumn(c);
    benchmark::DoNotOptimize(m.finish());
  }
  setCounters(state, o, n);
}

void BM_SequencePlain(benchmark::State& state) {
  const auto n = static_cast<size_t>(state.range(0));
  const SequenceOptions o = optionsOf(static_cast<int>(state.range(1)));
  const Columns& d = matrix(n);
  for (auto _ : state) benchmark::DoNotOptimize(ratvision::matching::testing::plainSequence(o, {n, n, false, 0}, d, 25));
  setCounters(state, o, n);
}

BENCHMARK(BM_SequenceStage)->ArgsProduct({{2000}, {0, 1, 2, 3}})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SequencePlain)->ArgsProduct({{2000}, {0, 1, 2, 3}})->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

