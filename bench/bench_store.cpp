// Template-store query speed at the OpenRatSLAM St Lucia template size
// (60 x 10 cells, shift 5, step 1), on templates cut from real-looking
// frames: intensity profiles (St Lucia preset) of the synthetic world at
// 640x480, each frame cut at 45 crop positions around the preset's box, so
// that a store holds what a real one does (neighbours alike, the rest far).
// Queries are frames of the second lap (a revisit, 0.8 gain), cycled.
//
// Each query asks for the 10 best templates (retrieval) or the learning
// decision (mean-gated best); `exact` is the double path, the others the
// fast path with one SIMD kernel each (portable C++, AVX2, AVX-512).
// Counters: cells_per_s (nominal cell comparisons: offsets x compared cells
// per template, as the store reports them) and rescored (share of scanned
// templates the fast path re-scored exactly).
//
// Also Nordland (../shared/data, when present): 1200 summer frames as the
// store, winter frames as queries, the default intensity profile (60 x 10).
//
// cpu/*: 64-byte loads (aligned or crossing a cache line) and 512-bit
// vpsadbw alone, the two things the AVX-512 kernel is made of.
//
// kernel/<name>/<templates>: one SIMD kernel alone on random byte blocks of
// the St Lucia geometry (600 bytes, 11 offsets 10 bytes apart, 500 compared
// bytes); 1k blocks (0.6 MB) stay in the L2 cache, 10k (6 MB) in L3, 100k
// (60 MB) come from memory. bytes_per_s is the block bytes read per second.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <cstdint>
#include <memory>
#include <random>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

#include <opencv2/core/utility.hpp>

#include "datasets/sequence.h"
#include "datasets/synthetic_world.h"
#include "descriptors/descriptor.h"
#include "descriptors/presets.h"
#include "matching/template_store.h"

namespace {
using namespace ratvision;
using descriptors::DenseDescriptor;

constexpr size_t kMaxTemplates = 100000;

constexpr size_t kQueries = 32;

struct Corpus {
  std::vector<DenseDescriptor> templates, queries;
  descriptors::ShiftedSad comparison;
  double threshold = 0.0;
};

DenseDescriptor dense(const descriptors::Descriptor& d, const cv::Mat& image) {
  return std::get<DenseDescriptor>(d.compute(image));
}

const Corpus& synthetic() {
  static const Corpus corpus = [] {
    cv::setNumThreads(1);
    datasets::SynthOptions o;
    o.width = 640;
    o.height = 480;
    o.loop_width = 40.0;  // a longer route: about 2,200 frames per lap
    o.loop_height = 30.0;
    const datasets::SyntheticWorld world(o);
    const descriptors::Preset& preset = descriptors::findPreset("openratslam_stlucia");
    std::vector<std::unique_ptr<descriptors::Descriptor>> cuts;
    for (int dy : {-20, -10, 0, 10, 20})
      for (int dx = -16; dx <= 16; dx += 4) {
        Json opt = preset.options;
        opt["image_crop_x_min"] = opt["image_crop_x_min"].get<int>() + dx;
        opt["image_crop_x_max"] = opt["image_crop_x_max"].get<int>() + dx;
        opt["image_crop_y_min"] = opt["image_crop_y_min"].get<int>() + dy;
        opt["image_crop_y_max"] = opt["image_crop_y_max"].get<int>() + dy;
        cuts.push_back(descriptors::Descriptor::create(preset.descriptor, opt));
      }
    Corpus c;
    const auto main = descriptors::Descriptor::create(preset.descriptor, preset.options);
    c.comparison = std::get<descriptors::ShiftedSad>(main->comparison());
    c.threshold = main->matchThreshold();
    size_t lap1 = 0;
    while (lap1 < world.size() && world.lapOf(lap1) == 0) ++lap1;
    for (size_t f = 0; f < lap1 && c.templates.size() < kMaxTemplates; ++f) {
      const cv::Mat image = world.render(f);
      for (const auto& d : cuts) {
        if (c.templates.size() < kMaxTemplates) c.templates.push_back(dense(*d, image));
      }
    }
    for (size_t i = 0; i < kQueries; ++i) c.queries.push_back(dense(*main, world.render(lap1 + 17 + i * 61)));
    return c;
  }();
  return corpus;
}

const Corpus* nordland() {
  static const std::unique_ptr<Corpus> corpus = []() -> std::unique_ptr<Corpus> {
    const std::filesystem::path root = "../shared/data/nordland-64x32";
    if (!std::filesystem::is_directory(root)) return nullptr;
    auto c = std::make_unique<Corpus>();
    const auto d = descriptors::Descriptor::create("intensity_profile", Json::object());
    c->comparison = std::get<descriptors::ShiftedSad>(d->comparison());
    c->threshold = d->matchThreshold();
    auto summer = datasets::openImageFolder(root / "summer");
    auto winter = datasets::openImageFolder(root / "winter");
    for (size_t i = 0; i < summer->size(); ++i) c->templates.push_back(dense(*d, summer->frame(i)));
    for (size_t i = 0; i < kQueries; ++i) c->queries.push_back(dense(*d, winter->frame(37 * i + 5)));
    return c;
  }();
  return corpus.get();
}

enum class Task { kRetrieval, kLearning };

void run(benchmark::State& state, const Corpus* corpus, std::optional<matching::SadKernel> kernel, Task task) {
  if (!corpus) {
    state.SkipWithError("../shared/data/nordland-64x32 is absent (run from the repository root)");
    return;
  }
  if (kernel && !matching::cpuSupports(*kernel)) {
    state.SkipWithError("this CPU has no such kernel");
    return;
  }
  const size_t n = std::min<size_t>(static_cast<size_t>(state.range(0)), corpus->templates.size());
  const DenseDescriptor& first = corpus->templates[0];
  matching::TemplateStore store(first.rows, first.cols, corpus->comparison,
                                kernel ? matching::StorePath::kFast : matching::StorePath::kExact, kernel);
  for (size_t i = 0; i < n; ++i) store.add(corpus->templates[i]);
  std::vector<matching::PreparedQuery> queries;
  for (const auto& q : corpus->queries) queries.push_back(store.prepare(q));
  size_t i = 0;
  for (auto _ : state) {
    const matching::PreparedQuery& q = queries[i++ % queries.size()];
    if (task == Task::kRetrieval) {
      benchmark::DoNotOptimize(store.best(q, static_cast<uint32_t>(n), 10));
    } else {
      benchmark::DoNotOptimize(store.bestGated(q, corpus->threshold));
    }
  }
  const double cells_per_template = static_cast<double>(store.numOffsets()) * store.comparedCells();
  state.counters["templates"] = static_cast<double>(n);
  state.counters["cells_per_s"] = benchmark::Counter(static_cast<double>(n) * cells_per_template,
                                                     benchmark::Counter::kIsIterationInvariantRate);
  if (kernel) {
    const matching::FastPathStats s = store.stats();
    state.counters["rescored"] = s.scanned ? static_cast<double>(s.rescored) / static_cast<double>(s.scanned) : 0.0;
  }
}

void kernelOnly(benchmark::State& state, matching::SadKernel kernel) {
  if (!matching::cpuSupports(kernel)) {
    state.SkipWithError("this CPU has no such kernel");
    return;
  }
  // The St Lucia store's geometry: 10 x 60 blocks, 11 offsets one column
  // (10 bytes) apart, 500 compared bytes.
  const size_t n = static_cast<size_t>(state.range(0));
  const size_t stride = 600;
  const int offsets = 11, offset_bytes = 10, length = 500;
  std::vector<uint8_t> templates(n * stride + 64), query(length + 64);
  std::mt19937 rng(1);
  for (auto& b : templates) b = static_cast<uint8_t>(rng());
  for (auto& b : query) b = static_cast<uint8_t>(rng());
  std::vector<uint32_t> sums(n);
  std::vector<int32_t> best(n);
  const matching::SadBatch batch{query.data(), templates.data(), stride, offsets, offset_bytes, length};
  for (auto _ : state) {
    matching::sadBest(kernel, batch, n, sums.data(), best.data());
    benchmark::DoNotOptimize(sums.data());
  }
  state.counters["cells_per_s"] = benchmark::Counter(static_cast<double>(n) * offsets * length,
                                                     benchmark::Counter::kIsIterationInvariantRate);
  state.counters["bytes_per_s"] = benchmark::Counter(static_cast<double>(n) * stride,
                                                     benchmark::Counter::kIsIterationInvariantRate);
}

// The same blocks only read (summed as 64-bit words): how fast this core
// draws them from the cache or from memory when it does nothing else.
void readOnly(benchmark::State& state) {
  const size_t n = static_cast<size_t>(state.range(0));
  std::vector<uint64_t> words(n * 75);  // 600 bytes a block; n * 75 is a multiple of 8 for the n used
  std::mt19937_64 rng(1);
  for (auto& w : words) w = rng();
  for (auto _ : state) {
    uint64_t sum[8] = {};  // eight chains, so that the adds keep up with the loads
    for (size_t i = 0; i < words.size(); i += 8)
      for (size_t k = 0; k < 8; ++k) sum[k] += words[i + k];
    benchmark::DoNotOptimize(sum);
  }
  state.counters["bytes_per_s"] = benchmark::Counter(static_cast<double>(n) * 600,
                                                     benchmark::Counter::kIsIterationInvariantRate);
}

#if defined(__x86_64__)
// What bounds a 512-bit SAD kernel on this core: 64-byte loads from the L1
// cache (aligned, or each crossing a cache line) and vpsadbw on registers.
// Compiled for AVX-512 function by function; run only where the CPU has it.
constexpr long kCpuReps = 1000;
constexpr __mmask8 kAllLanes = 0xff;

__attribute__((target("avx512f,avx512bw"))) uint64_t laneTotal(const __m512i* v, size_t n) {
  uint64_t sum = 0;
  for (size_t i = 0; i < n; ++i) {
    alignas(64) uint64_t lanes[8];
    _mm512_store_si512(lanes, v[i]);
    for (uint64_t x : lanes) sum += x;
  }
  return sum;
}

__attribute__((target("avx512f,avx512bw"), noinline)) uint64_t loads64(const uint8_t* p) {
  __m512i acc[8];
  for (auto& a : acc) a = _mm512_setzero_si512();
  for (long r = 0; r < kCpuReps; ++r) {
    for (int i = 0; i < 16; ++i) acc[i & 7] = _mm512_maskz_add_epi64(kAllLanes, acc[i & 7], _mm512_loadu_si512(p + 64 * i));
    asm volatile("" : "+r"(p));  // the loads are redone every time
  }
  return laneTotal(acc, sizeof(acc) / sizeof(acc[0]));
}

__attribute__((target("avx512f,avx512bw"), noinline)) uint64_t sads64() {
  __m512i acc[12], x[12];
  for (int i = 0; i < 12; ++i) {
    acc[i] = _mm512_setzero_si512();
    x[i] = _mm512_set1_epi64(i * 0x0101010101010101LL);
  }
  __m512i q = _mm512_set1_epi64(0x0303030303030303LL);
  for (long r = 0; r < kCpuReps; ++r) {
    for (int i = 0; i < 12; ++i) acc[i] = _mm512_maskz_add_epi64(kAllLanes, acc[i], _mm512_sad_epu8(x[i], q));
    asm volatile("" : "+v"(q));  // 12 independent SADs per round, redone every round
  }
  return laneTotal(acc, sizeof(acc) / sizeof(acc[0]));
}

void cpuLoads(benchmark::State& state, size_t offset) {
  if (!matching::cpuSupports(matching::SadKernel::kAvx512)) {
    state.SkipWithError("this CPU has no AVX-512");
    return;
  }
  alignas(64) static uint8_t buffer[64 * 17] = {};
  for (auto _ : state) benchmark::DoNotOptimize(loads64(buffer + offset));
  state.counters["loads_per_s"] = benchmark::Counter(16.0 * kCpuReps, benchmark::Counter::kIsIterationInvariantRate);
}

void cpuSads(benchmark::State& state) {
  if (!matching::cpuSupports(matching::SadKernel::kAvx512)) {
    state.SkipWithError("this CPU has no AVX-512");
    return;
  }
  for (auto _ : state) benchmark::DoNotOptimize(sads64());
  state.counters["sads_per_s"] = benchmark::Counter(12.0 * kCpuReps, benchmark::Counter::kIsIterationInvariantRate);
}
#endif

void registerAll() {
#if defined(__x86_64__)
  benchmark::RegisterBenchmark("cpu/load64/aligned", [](benchmark::State& s) { cpuLoads(s, 0); });
  benchmark::RegisterBenchmark("cpu/load64/crossing", [](benchmark::State& s) { cpuLoads(s, 10); });
  benchmark::RegisterBenchmark("cpu/vpsadbw512", cpuSads);
#endif
  benchmark::RegisterBenchmark("kernel/read", readOnly)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);
  for (auto [name, kernel] : {std::pair{"avx2", matching::SadKernel::kAvx2},
                              std::pair{"avx512", matching::SadKernel::kAvx512}}) {
    benchmark::RegisterBenchmark((std::string("kernel/") + name).c_str(),
                                 [kernel](benchmark::State& s) { kernelOnly(s, kernel); })
        ->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);
  }
  using matching::SadKernel;
  const std::vector<std::pair<std::string, std::optional<SadKernel>>> paths = {
      {"exact", std::nullopt}, {"portable", SadKernel::kPortable}, {"avx2", SadKernel::kAvx2},
      {"avx512", SadKernel::kAvx512}};
  for (const auto& [task_name, task] : {std::pair{"retrieval", Task::kRetrieval}, std::pair{"learning", Task::kLearning}}) {
    for (const auto& [name, kernel] : paths) {
      benchmark::RegisterBenchmark(("synthetic_" + std::string(task_name) + "/" + name).c_str(),
                                   [kernel, task](benchmark::State& s) { run(s, &synthetic(), kernel, task); })
          ->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);
    }
    for (const auto& [name, kernel] : paths) {
      benchmark::RegisterBenchmark(("nordland_" + std::string(task_name) + "/" + name).c_str(),
                                   [kernel, task](benchmark::State& s) { run(s, nordland(), kernel, task); })
          ->Arg(1200)->Unit(benchmark::kMillisecond);
    }
  }
}

const bool kRegistered = (registerAll(), true);

}  // namespace
