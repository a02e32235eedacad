// Template-store query speed at the OpenRatSLAM St Lucia template size
// (60 x 10 cells, shift 5, step 1): one query against every template of a
// store of 1k, 10k and 100k, for the 8-bit SIMD fast path and the scalar
// double exact path. Counters: templates_per_s and cells_per_s (cell
// comparisons: 11 offsets x 50 columns x 10 rows per template).
#include <benchmark/benchmark.h>

#include <random>

#include "matching/template_store.h"

namespace {
using namespace ratvision;

descriptors::DenseDescriptor randomTemplate(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  descriptors::DenseDescriptor d{10, 60, std::vector<double>(600)};
  for (double& v : d.values) v = u(rng);
  return d;
}

void queryStore(benchmark::State& state, matching::StorePath path) {
  const auto n = static_cast<uint32_t>(state.range(0));
  const descriptors::ShiftedSad st_lucia{5, 1, false, 1.0};
  matching::TemplateStore store(10, 60, st_lucia, path);
  std::mt19937 rng(1);
  for (uint32_t i = 0; i < n; ++i) store.add(randomTemplate(rng));
  const matching::PreparedQuery q = store.prepare(randomTemplate(rng));
  for (auto _ : state) {
    auto all = store.compareAll(q, n);
    benchmark::DoNotOptimize(all.data());
  }
  const double cells_per_template = 11.0 * store.comparedCells();
  state.counters["templates_per_s"] =
      benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["cells_per_s"] = benchmark::Counter(static_cast<double>(n) * cells_per_template,
                                                     benchmark::Counter::kIsIterationInvariantRate);
}

void fast(benchmark::State& state) { queryStore(state, matching::StorePath::kFast); }
void scalar(benchmark::State& state) { queryStore(state, matching::StorePath::kExact); }

}  // namespace

BENCHMARK(fast)->Name("store_fast")->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK(scalar)->Name("store_scalar")->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);
