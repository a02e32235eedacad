#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <numbers>
#include <thread>

#include <opencv2/core/version.hpp>

#include "apps/commands.h"
#include "apps/console.h"
#include "apps/data_options.h"
#include "apps/progress.h"
#include "common/error.h"
#include "common/file_io.h"
#include "common/output_folder.h"
#include "datasets/synthetic_world.h"
#include "descriptors/descriptor.h"
#include "descriptors/presets.h"
#include "eval/run_folder.h"
#include "matching/sad_kernels.h"

namespace ratvision::apps {

void addBenchCommand(CLI::App& app, BenchArgs& a) {
  CLI::App* c = app.add_subcommand(
      "bench", "Loop-closure benchmark: every descriptor, retrieval and learning mode, a run folder");
  addDataOptions(c, a.data, true);
  c->add_option("--preset", a.presets, "Built-in preset to run (repeatable; see `ratvision presets`)");
  c->add_flag("--all-presets", a.all_presets,
              "Run every descriptor's defaults and every preset that fits the images");
  c->add_option("--config", a.config, "Descriptor config JSON file {descriptor, options, sequence, source}");
  c->add_option("--sequence", a.sequences,
                "Also run every dense descriptor with this sequence stage: a preset that has one "
                "(openseqslam, openseqslam2) or a JSON file of sequence options (repeatable; docs/sequence.md)");
  c->add_option("--k", a.top_k, "Matches kept per query (recall@N up to 25 needs 25), besides those on soft-only pairs")->capture_default_str()->check(integerIn(1, 1000));
  c->add_option("--store", a.store, "Template store path: fast (8-bit, SIMD) or exact (double)")
      ->capture_default_str()
      ->check(CLI::IsMember({"fast", "exact"}));
  c->add_option("--threads", a.threads, "Retrieval/learning tasks run in parallel (0 = one per core)")
      ->capture_default_str()
      ->check(integerIn(0, 256));
  c->add_option("--out", a.out, "Run folder (default runs/<date-time>)");
  c->add_flag("--force", a.force, "Replace an earlier RatVision run folder");
  c->add_flag("--quiet", a.quiet, "No progress output");
}

int runBench(const BenchArgs& a, const std::string& command_line) {
  const datasets::SynthOptions so = checkDataArgs(a.data);

  // Configuration errors first: named presets and config files are read
  // and their options checked before anything is made or loaded.
  std::vector<eval::DescriptorSpec> specs = namedSpecs(a.presets, a.config);
  if (a.all_presets && !specs.empty()) throwConfig("--all-presets runs every preset; drop --preset/--config");

  // Then the output folder: a location that cannot be written fails now,
  // not after the benchmark.
  const std::vector<NamedSequence> sequences = namedSequences(a.sequences);
  std::vector<std::filesystem::path> inputs = inputPaths(a.data);
  if (!a.config.empty()) inputs.emplace_back(a.config);
  for (const NamedSequence& s : sequences)
    if (s.file) inputs.emplace_back(s.where);
  OutputFolder out = a.out.empty() ? OutputFolder::unique("runs", timestamp("%Y%m%d-%H%M%S"), "bench", inputs)
                                   : OutputFolder(a.out, a.force, "bench", inputs);

  LoadedData data = loadData(a.data, so, a.quiet, "bench");
  std::unique_ptr<datasets::Sequence>& ref = data.ref;
  std::unique_ptr<datasets::Sequence>& query = data.query;
  const datasets::GroundTruth& gt = data.gt;

  // The descriptor runs: every descriptor's defaults (and the presets that fit) unless named.
  if (specs.empty()) {
    specs = defaultSpecs();
    if (a.all_presets) {
      const cv::Size size = ref->frame(0).size();
      for (const auto& p : descriptors::builtinPresets()) {
        try {
          descriptors::Descriptor::create(p.descriptor, p.options, p.where)->checkImageSize(size);
          specs.push_back(specOf(p));
        } catch (const Error&) {
          // presets that do not fit the synthetic frames are left out of the default run
        }
      }
    }
  }

  specs = withSequences(specs, sequences);

  const eval::Posing posing = posingOf(data, a.data.min_gap);
  eval::BenchmarkOptions options;
  options.top_k = a.top_k;
  options.store_path = matching::parseStorePath(a.store);
  options.skip_bad_frames = a.data.skip_bad_frames;
  options.threads = a.threads > 0 ? a.threads : std::max(1u, std::thread::hardware_concurrency());

  if (!a.quiet) {
    std::fprintf(userErr(), "ratvision bench: %zu + %zu frames, min gap %zu frames, %zu ground-truth pairs, store %s\n",
                 ref->size(), query ? query->size() : size_t{0}, a.data.min_gap, gt.numPairs(), a.store.c_str());
  }
  Progress progress(a.quiet);
  const auto t0 = std::chrono::steady_clock::now();
  eval::BenchmarkResult result = eval::runBenchmark(
      specs, posing, options, [&](const std::string& s, size_t d, size_t n) { progress.update(s, d, n); });
  progress.finish();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  Json context = {{"command_line", command_line},
                  {"created", timestamp("%Y-%m-%dT%H:%M:%S%z")},
                  {"software", softwareJson()},
                  {"dataset", data.dataset},
                  {"config", {{"min_gap", a.data.min_gap}, {"top_k", a.top_k}, {"store", a.store},
                              {"threads", options.threads},
                              {"skip_bad_frames", a.data.skip_bad_frames}}},
                  {"total_seconds", seconds}};
  std::fputs(eval::formatTable(result).c_str(), stdout);
  eval::writeRunFolder(result, context, out.path());
  out.commit();
  if (!result.bad_frames.empty() && !a.quiet)
    std::fprintf(userErr(), "skipped %zu undecodable frames (listed in results.json)\n", result.bad_frames.size());
  if (!a.quiet) std::fprintf(userErr(), "wrote %s (%.1f s)\n", out.target().c_str(), seconds);
  return 0;
}

}  // namespace ratvision::apps
