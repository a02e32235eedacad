// ORB: extraction time per frame, and the feature store's LSH search against
// brute force (recall of the brute-force best template, speed-up, ms per
// query) at 1k and 10k templates. Run on one core:
//   taskset -c 1 build-orb/bench/bench_orb
// Linked with benchmark::benchmark_main, so no BENCHMARK_MAIN here.
//
// Stores: the reference frames of a dataset first, then distractor
// templates up to the store size. Distractors are frames of other places:
// synthetic worlds of seeds 101, 102, ... (one lap each, every frame), at the
// dataset's image size, described with the same ORB options. Replicating or
// perturbing real frames would make near-ties of the true best and measure
// tie-breaking instead of search.
//  - corridor: /work/shared/data/corridor-160x120, ref (111) as the first
//    templates, the query traversal (111 frames) as queries (every 3rd at 10k).
//  - synth640: synthetic world seed 1 at 640x480, lap 0 (444 frames) as the
//    first templates, every 20th frame of lap 1 as queries (23).
// Counters: recall = share of queries whose LSH best is the brute-force best
// template; true_lsh / true_brute = share whose best is within 2 frames of
// the ground truth; speedup = brute-force ms / LSH ms per query.
#include <benchmark/benchmark.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <memory>

#include <opencv2/core/utility.hpp>

#include "datasets/sequence.h"
#include "datasets/synthetic_world.h"
#include "descriptors/orb.h"
#include "matching/feature_store.h"
#include "matching/flann_lsh.h"

#include "common/allocator.h"

// As the command line runs (common/allocator.h).
static const bool kHeapKept = (ratvision::keepLargeBuffersInHeap(), true);

namespace {
using namespace ratvision;
namespace fs = std::filesystem;
using descriptors::FeatureSet;
using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

descriptors::Orb orbFor(int nfeatures) {
  descriptors::OrbOptions o;
  o.nfeatures = nfeatures;
  return descriptors::Orb(o);
}

struct Dataset {
  std::vector<FeatureSet> templates;  // refs first, then distractors
  size_t num_refs = 0;
  std::vector<FeatureSet> queries;
  std::vector<size_t> query_truth;  // ref index of each query's place
  double features_per_template = 0;
};

// Distractor templates of other synthetic worlds at this size.
void addDistractors(Dataset& d, cv::Size size, size_t total, const descriptors::Orb& orb) {
  for (uint64_t seed = 101; d.templates.size() < total; ++seed) {
    datasets::SynthOptions so;
    so.width = size.width;
    so.height = size.height;
    so.seed = seed;
    so.laps = 1;
    datasets::SyntheticWorld world(so);
    for (size_t f = 0; f < world.size() && d.templates.size() < total; ++f)
      d.templates.push_back(orb.computeFeatures(world.render(f)));
  }
}

void finishStats(Dataset& d) {
  double n = 0;
  for (const auto& t : d.templates) n += t.descriptors.rows;
  d.features_per_template = n / static_cast<double>(d.templates.size());
}

const fs::path kCorridor = "/work/shared/data/corridor-160x120";

// name: "corridor" or "synth640"; cached per (name, size).
const Dataset* dataset(const std::string& name, size_t size) {
  static std::map<std::pair<std::string, size_t>, std::unique_ptr<Dataset>> cache;
  auto& slot = cache[{name, size}];
  if (slot) return slot.get();
  auto d = std::make_unique<Dataset>();
  const descriptors::Orb orb = orbFor(500);
  if (name == "corridor") {
    if (!fs::exists(kCorridor)) return nullptr;
    auto ref = datasets::openImageFolder(kCorridor / "ref");
    auto query = datasets::openImageFolder(kCorridor / "query");
    cv::Size frame_size;
    for (size_t i = 0; i < ref->size(); ++i) {
      const cv::Mat img = ref->frame(i);
      frame_size = img.size();
      d->templates.push_back(orb.computeFeatures(img));
    }
    d->num_refs = d->templates.size();
    const size_t stride = size >= 10000 ? 3 : 1;
    for (size_t i = 0; i < query->size(); i += stride) {
      d->queries.push_back(orb.computeFeatures(query->frame(i)));
      d->query_truth.push_back(i);
    }
    addDistractors(*d, frame_size, size, orb);
  } else {
    datasets::SynthOptions so;
    so.width = 640;
    so.height = 480;
    datasets::SyntheticWorld world(so);
    const size_t lap = 444;
    for (size_t f = 0; f < lap; ++f) d->templates.push_back(orb.computeFeatures(world.render(f)));
    d->num_refs = lap;
    for (size_t f = lap; f < world.size(); f += 20) {
      d->queries.push_back(orb.computeFeatures(world.render(f)));
      d->query_truth.push_back(f - lap);
    }
    addDistractors(*d, {640, 480}, size, orb);
  }
  finishStats(*d);
  slot = std::move(d);
  return slot.get();
}

struct Reference {
  std::vector<uint32_t> best;
  double ms_per_query = 0;
};

bool trueMatch(const Dataset& d, size_t q, uint32_t id) {
  return id < d.num_refs && std::abs(static_cast<long>(id) - static_cast<long>(d.query_truth[q])) <= 2;
}

// Brute-force best per query, computed once per dataset and size.
const Reference& reference(const std::string& name, size_t size, const Dataset& d) {
  static std::map<std::pair<std::string, size_t>, Reference> cache;
  auto it = cache.find({name, size});
  if (it != cache.end()) return it->second;
  descriptors::FeatureMatching m;
  m.index = "brute_force";
  matching::FeatureStore store(m);
  for (const auto& t : d.templates) store.add(t);
  Reference r;
  const auto t0 = Clock::now();
  for (const auto& q : d.queries) r.best.push_back(store.bestBruteForce(q, static_cast<uint32_t>(size), 1)[0].id);
  r.ms_per_query = msSince(t0) / static_cast<double>(d.queries.size());
  return cache[{name, size}] = r;
}

// Args: size, tables, key bits, multi-probe, neighbours.
void lshRecall(benchmark::State& state, const std::string& name) {
  cv::setNumThreads(1);
  const auto size = static_cast<size_t>(state.range(0));
  const Dataset* d = dataset(name, size);
  if (!d) {
    state.SkipWithError("dataset not found");
    return;
  }
  const Reference& ref = reference(name, size, *d);
  descriptors::FeatureMatching m;
  m.lsh_tables = static_cast<int>(state.range(1));
  m.lsh_key_bits = static_cast<int>(state.range(2));
  m.lsh_multi_probe = static_cast<int>(state.range(3));
  m.lsh_neighbours = static_cast<int>(state.range(4));
  matching::FeatureStore store(m);
  const auto t0 = Clock::now();
  for (const auto& t : d->templates) store.add(t);
  const double add_ms = msSince(t0);
  size_t agree = 0, true_lsh = 0, true_brute = 0;
  double lsh_ms = 0;
  for (auto _ : state) {
    agree = true_lsh = true_brute = 0;
    const auto t1 = Clock::now();
    for (size_t q = 0; q < d->queries.size(); ++q) {
      const auto best = store.bestLsh(d->queries[q], static_cast<uint32_t>(size), 1);
      agree += best[0].id == ref.best[q];
      true_lsh += trueMatch(*d, q, best[0].id);
      true_brute += trueMatch(*d, q, ref.best[q]);
    }
    lsh_ms = msSince(t1) / static_cast<double>(d->queries.size());
  }
  const auto nq = static_cast<double>(d->queries.size());
  state.counters["recall"] = static_cast<double>(agree) / nq;
  state.counters["true_lsh"] = static_cast<double>(true_lsh) / nq;
  state.counters["true_brute"] = static_cast<double>(true_brute) / nq;
  state.counters["queries"] = nq;
  state.counters["brute_ms_per_query"] = ref.ms_per_query;
  state.counters["ms_per_query"] = lsh_ms;
  state.counters["speedup"] = ref.ms_per_query / lsh_ms;
  state.counters["add_ms_per_template"] = add_ms / static_cast<double>(size);
  state.counters["features_per_template"] = d->features_per_template;
}

void corridor(benchmark::State& s) { lshRecall(s, "corridor"); }
void synth640(benchmark::State& s) { lshRecall(s, "synth640"); }

void lshArgs(benchmark::internal::Benchmark* b) {
  for (auto [t, k, p, n] : std::vector<std::array<int64_t, 4>>{
           {4, 12, 0, 4}, {6, 14, 1, 4}, {6, 16, 1, 4}, {8, 16, 2, 4}, {6, 20, 2, 4}, {6, 16, 1, 8}}) {
    b->Args({1000, t, k, p, n});
  }
  for (auto [t, k, p, n] : std::vector<std::array<int64_t, 4>>{{4, 12, 0, 4}, {6, 14, 1, 4}, {6, 16, 1, 8}})
    b->Args({10000, t, k, p, n});
  b->ArgNames({"templates", "tables", "key_bits", "probe", "nn"})->Unit(benchmark::kMillisecond)->Iterations(1);
}

// Filling the LSH index (default tables) with 10k corridor templates: the
// tables are made once, seeded, and every row is hashed into each of them.
void lshAdd(benchmark::State& state) {
  const Dataset* d = dataset("corridor", 10000);
  if (!d) {
    state.SkipWithError("dataset not found");
    return;
  }
  for (auto _ : state) {
    matching::FlannLsh lsh(matching::LshParams{});
    for (const auto& t : d->templates) lsh.add(t.descriptors.ptr<uint8_t>(), static_cast<size_t>(t.descriptors.rows));
    benchmark::DoNotOptimize(lsh.size());
  }
  state.counters["templates"] = static_cast<double>(d->templates.size());
}

// ORB extraction per frame on synthetic frames (20 places, cycled).
void extract(benchmark::State& state) {
  cv::setNumThreads(1);
  datasets::SynthOptions so;
  so.width = static_cast<int>(state.range(0));
  so.height = static_cast<int>(state.range(1));
  datasets::SyntheticWorld world(so);
  std::vector<cv::Mat> frames;
  for (size_t f = 0; f < world.size() && frames.size() < 20; f += 40) frames.push_back(world.render(f));
  const descriptors::Orb orb = orbFor(static_cast<int>(state.range(2)));
  size_t i = 0;
  double features = 0;
  for (auto _ : state) {
    const FeatureSet f = orb.computeFeatures(frames[i++ % frames.size()]);
    features += f.descriptors.rows;
    benchmark::DoNotOptimize(f.descriptors.data);
  }
  state.counters["features"] = features / static_cast<double>(state.iterations());
}

}  // namespace

BENCHMARK(extract)->Name("orb_extract")->ArgNames({"w", "h", "nfeatures"})
    ->Args({640, 480, 500})->Args({640, 480, 1000})->Args({160, 120, 500})->Unit(benchmark::kMillisecond);
BENCHMARK(lshAdd)->Name("lsh_add_corridor10k")->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(corridor)->Name("lsh_corridor")->Apply(lshArgs);
BENCHMARK(synth640)->Name("lsh_synth640")->Apply(lshArgs);
