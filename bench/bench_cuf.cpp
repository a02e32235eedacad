// The Causal Update filter's step by the number of hypotheses: prediction
// plus Algorithm IV.1 with one evidence Gaussian that consents with one
// hypothesis (a vote) or with none (a new hypothesis, then the cap). Each
// iteration resets the belief to the same N hypotheses first (included in
// the time; BM_CufReset alone measures it). Goal: under 20 us with 10.
// Run: taskset -c 1 build/bench/bench_cuf
#include <benchmark/benchmark.h>

#include <cstdint>

#include "slam/cuf.h"

namespace {

using ratvision::slam::CausalUpdateFilter;
using ratvision::slam::CufGaussian;
using ratvision::slam::CufMixture;
using ratvision::slam::CufOptions;
using ratvision::slam::FrameInput;

// N hypotheses 10 m apart along a diagonal (no two in consent), the first the heaviest.
CufMixture belief(int n) {
  CufMixture m;
  for (int i = 0; i < n; ++i) {
    CufGaussian g;
    g.mean = {10.0 * i, 5.0 * i, 0.1 * i};
    g.cov << 1.0, 0.2, 0.05, 0.2, 1.5, 0.02, 0.05, 0.02, 0.05;
    g.weight = i == 0 ? 2.0 : 1.0;
    m.push_back(g);
  }
  return m;
}

// A filter holding template 0, learnt at hypothesis 0 (consenting) or 1 km away.
CausalUpdateFilter filterWithTemplate(const CufMixture& m, bool consenting) {
  CausalUpdateFilter f{CufOptions{}};
  CufMixture learn = m;
  if (!consenting) learn.front().mean.x() += 1000.0;
  f.setMixture(learn);
  FrameInput in;
  in.template_id = 0;
  in.new_template = true;
  in.dt = 0.0;
  f.step(in);
  return f;
}

void step(benchmark::State& state, bool consenting) {
  const int n = static_cast<int>(state.range(0));
  const CufMixture m = belief(n);
  CausalUpdateFilter f = filterWithTemplate(m, consenting);
  FrameInput in;
  in.template_id = 0;
  in.odo = {5.0, 0.1};
  in.dt = 0.1;
  for (auto _ : state) {
    f.setMixture(m);
    f.step(in);
    benchmark::DoNotOptimize(f.pose());
  }
  state.counters["hypotheses_after"] = static_cast<double>(f.hypotheses());
}

void BM_CufStepVote(benchmark::State& state) { step(state, true); }
void BM_CufStepNewHypothesis(benchmark::State& state) { step(state, false); }
BENCHMARK(BM_CufStepVote)->Arg(1)->Arg(2)->Arg(5)->Arg(10);
BENCHMARK(BM_CufStepNewHypothesis)->Arg(1)->Arg(2)->Arg(5)->Arg(10);

void BM_CufReset(benchmark::State& state) {
  const CufMixture m = belief(static_cast<int>(state.range(0)));
  CausalUpdateFilter f{CufOptions{}};
  for (auto _ : state) {
    f.setMixture(m);
    benchmark::DoNotOptimize(f.mixture().data());
  }
}
BENCHMARK(BM_CufReset)->Arg(10);

// Path integration only (a blank frame), which leaves the belief's size unchanged.
void BM_CufStepBlank(benchmark::State& state) {
  CausalUpdateFilter f{CufOptions{}};
  f.setMixture(belief(static_cast<int>(state.range(0))));
  FrameInput in;
  in.odo = {5.0, 0.1};
  in.dt = 0.1;
  for (auto _ : state) {
    f.step(in);
    benchmark::DoNotOptimize(f.pose());
  }
}
BENCHMARK(BM_CufStepBlank)->Arg(10);

void BM_CufConsent(benchmark::State& state) {
  const CufMixture m = belief(2);
  for (auto _ : state) benchmark::DoNotOptimize(CausalUpdateFilter::consent(m[0], m[1]));
}
BENCHMARK(BM_CufConsent);

void BM_CufFuse(benchmark::State& state) {
  const CufMixture m = belief(2);
  for (auto _ : state) benchmark::DoNotOptimize(CausalUpdateFilter::fuse(m[0], m[1]));
}
BENCHMARK(BM_CufFuse);

}  // namespace
