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
namespace {

std::string timestamp(const char* format) {
  std::time_t t = std::time(nullptr);
  std::tm tm{};
  localtime_r(&t, &tm);
  char buf[64];
  std::strftime(buf, sizeof buf, format, &tm);
  return buf;
}

eval::DescriptorSpec specOf(const descriptors::Preset& p) {
  return {p.name, p.name, p.source, p.descriptor, p.options, false, p.where};
}

double headingTolerance(double deg) { return deg < 0 ? -1.0 : deg * std::numbers::pi / 180.0; }

Json softwareJson() {
  return {{"ratvision", RATVISION_VERSION},
          {"opencv", CV_VERSION},
          {"nlohmann_json", std::to_string(NLOHMANN_JSON_VERSION_MAJOR) + "." +
                                std::to_string(NLOHMANN_JSON_VERSION_MINOR) + "." +
                                std::to_string(NLOHMANN_JSON_VERSION_PATCH)},
          {"compiler", __VERSION__},
          {"sad_kernel", matching::toString(matching::fastestSadKernel())}};
}

}  // namespace

void addBenchCommand(CLI::App& app, BenchArgs& a) {
  CLI::App* c = app.add_subcommand(
      "bench", "Loop-closure benchmark: every descriptor, retrieval and learning mode, a run folder");
  c->add_option("--ref", a.ref, "Reference traversal: image folder (needs --query and --gt)");
  c->add_option("--query", a.query, "Query traversal: image folder, matched against all references");
  c->add_option("--images", a.images, "One sequence: image folder, each frame matched against its past");
  c->add_option("--video", a.video, "One sequence from a video file");
  c->add_option("--gt", a.gt, "Ground-truth match list CSV query,ref[,hard] (0-based)");
  c->add_option("--gt-positions", a.gt_positions, "Ground-truth positions CSV frame,x,y[,theta] (one sequence)");
  c->add_option("--gt-radius", a.gt_radius, "Revisit radius for positions, metres (default 1.0; synthetic 0.5)")
      ->check(positiveNumber(1e6));
  c->add_option("--gt-heading-deg", a.gt_heading_deg, "Revisit heading tolerance when theta is known, degrees (-1 = ignore)")
      ->capture_default_str()
      ->check(headingDegrees());
  c->add_option("--preset", a.presets, "Built-in preset to run (repeatable; see `ratvision presets`)");
  c->add_flag("--all-presets", a.all_presets,
              "Run every descriptor's defaults and every preset that fits the images");
  c->add_option("--config", a.config, "Descriptor config JSON file {descriptor, options, source}");
  c->add_option("--synth-config", a.synth_config, "Synthetic world options JSON (default data only)");
  c->add_option("--min-gap", a.min_gap, "Frames: frame t is compared with frames before t - gap")
      ->capture_default_str()
      ->check(integerIn(0, kMaxFrames));
  c->add_option("--k", a.top_k, "Matches kept per query")->capture_default_str()->check(integerIn(1, 1000));
  c->add_option("--store", a.store, "Template store path: fast (8-bit, SIMD) or exact (double)")
      ->capture_default_str()
      ->check(CLI::IsMember({"fast", "exact"}));
  c->add_option("--threads", a.threads, "Retrieval/learning tasks run in parallel (0 = one per core)")
      ->capture_default_str()
      ->check(integerIn(0, 256));
  c->add_option("--max-pixels", a.max_pixels, "Largest frame accepted, pixels (width x height)")
      ->capture_default_str()
      ->check(integerIn(1, kMaxPixelsLimit));
  c->add_option("--out", a.out, "Run folder (default runs/<date-time>)");
  c->add_flag("--force", a.force, "Replace an earlier RatVision run folder");
  c->add_flag("--skip-bad-frames", a.skip_bad_frames, "Skip undecodable frames (listed in results.json)");
  c->add_flag("--quiet", a.quiet, "No progress output");
}

int runBench(const BenchArgs& a, const std::string& command_line) {
  const bool two = !a.ref.empty() || !a.query.empty();
  const bool one = !a.images.empty() || !a.video.empty();
  if (two && (a.ref.empty() || a.query.empty())) throwConfig("--ref and --query go together");
  if (two && one) throwConfig("give either --ref/--query or --images/--video, not both");
  if (!a.images.empty() && !a.video.empty()) throwConfig("give --images or --video, not both");
  const bool synthetic = !two && !one;
  if (!synthetic && a.gt.empty() && a.gt_positions.empty())
    throwConfig("real data needs ground truth: --gt FILE or --gt-positions FILE");
  if (!a.gt.empty() && !a.gt_positions.empty()) throwConfig("give --gt or --gt-positions, not both");
  if (two && !a.gt_positions.empty()) throwConfig("--gt-positions works for one sequence; use --gt for two traversals");
  if (synthetic && (!a.gt.empty() || !a.gt_positions.empty()))
    throwConfig("--gt needs data: --ref/--query, --images or --video");
  if (!synthetic && !a.synth_config.empty()) throwConfig("--synth-config applies to the built-in synthetic data only");

  // Configuration errors first: named presets and config files are read
  // and their options checked before anything is made or loaded.
  std::vector<eval::DescriptorSpec> specs;
  for (const auto& name : a.presets) specs.push_back(specOf(descriptors::findPreset(name)));
  if (!a.config.empty()) specs.push_back(specOf(descriptors::loadConfigFile(a.config)));
  if (a.all_presets && !specs.empty()) throwConfig("--all-presets runs every preset; drop --preset/--config");
  for (const auto& spec : specs) descriptors::Descriptor::create(spec.descriptor, spec.options, spec.where);
  datasets::SynthOptions so;
  if (!a.synth_config.empty()) {
    so = optionsFromJson<datasets::SynthOptions>(readJsonFile(a.synth_config), a.synth_config);
  }

  // Then the output folder: a location that cannot be written fails now,
  // not after the benchmark.
  OutputFolder out = a.out.empty() ? OutputFolder::unique("runs", timestamp("%Y%m%d-%H%M%S"), "bench")
                                   : OutputFolder(a.out, a.force, "bench");

  // The data and its ground truth.
  std::unique_ptr<datasets::Sequence> ref, query;
  datasets::GroundTruth gt;
  Json dataset;
  if (synthetic) {
    datasets::SyntheticWorld world(so);
    const double radius = a.gt_radius < 0 ? 0.5 : a.gt_radius;
    gt = datasets::revisitsFromPoses(world.poses(), radius, a.min_gap, headingTolerance(a.gt_heading_deg));
    ref = datasets::openSynthetic(std::move(world));
    dataset = {{"posing", "one_sequence"},
               {"source", "synthetic"},
               {"synthetic", optionsToJson(so)},
               {"ground_truth", {{"from", "poses"}, {"radius_m", radius}, {"heading_deg", a.gt_heading_deg}}}};
  } else if (two) {
    ref = datasets::openImageFolder(a.ref, a.max_pixels);
    query = datasets::openImageFolder(a.query, a.max_pixels);
    gt = datasets::loadMatchList(a.gt, query->size(), ref->size());
    dataset = {{"posing", "two_traversals"},
               {"ref", a.ref},
               {"query", a.query},
               {"ground_truth", {{"from", "match_list"}, {"file", a.gt}}}};
  } else {
    ref = a.images.empty() ? datasets::openVideo(a.video, a.max_pixels)
                           : datasets::openImageFolder(a.images, a.max_pixels);
    if (!a.gt.empty()) {
      size_t ignored = 0;
      gt = datasets::loadRevisitList(a.gt, ref->size(), a.min_gap, &ignored);
      dataset["ground_truth"] = {{"from", "match_list"}, {"file", a.gt}, {"ignored_within_gap", ignored}};
      if (ignored > 0 && !a.quiet) {
        std::fprintf(userErr(), "ratvision bench: warning: %zu rows of %s are within the min gap of %zu frames and were ignored\n",
                     ignored, a.gt.c_str(), a.min_gap);
      }
    } else {
      bool has_theta = false;
      auto poses = datasets::loadPositions(a.gt_positions, ref->size(), &has_theta);
      const double radius = a.gt_radius < 0 ? 1.0 : a.gt_radius;
      gt = datasets::revisitsFromPoses(poses, radius, a.min_gap,
                                       has_theta ? headingTolerance(a.gt_heading_deg) : -1.0);
      dataset["ground_truth"] = {{"from", "positions"}, {"file", a.gt_positions}, {"radius_m", radius},
                                 {"heading_deg", has_theta ? Json(a.gt_heading_deg) : Json(nullptr)}};
    }
    dataset["posing"] = "one_sequence";
    dataset["source"] = ref->source();
  }
  dataset["ground_truth"]["pairs"] = gt.numPairs();
  if (!two) {
    const std::string from = !a.gt.empty() ? a.gt : !a.gt_positions.empty() ? a.gt_positions : "synthetic poses";
    datasets::requireReachablePairs(gt, a.min_gap, from);
  }

  // The descriptor runs: every descriptor's defaults (and the presets that fit) unless named.
  if (specs.empty()) {
    for (const auto& name : descriptors::Descriptor::names()) specs.push_back({name, "", "defaults", name, Json::object(), true, ""});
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

  eval::Posing posing;
  posing.ref = ref.get();
  posing.query = query.get();
  posing.gt = &gt;
  posing.min_gap = a.min_gap;
  eval::BenchmarkOptions options;
  options.top_k = a.top_k;
  options.store_path = matching::parseStorePath(a.store);
  options.skip_bad_frames = a.skip_bad_frames;
  options.threads = a.threads > 0 ? a.threads : std::max(1u, std::thread::hardware_concurrency());

  if (!a.quiet) {
    std::fprintf(userErr(), "ratvision bench: %zu + %zu frames, min gap %zu frames, %zu ground-truth pairs, store %s\n",
                 ref->size(), query ? query->size() : size_t{0}, a.min_gap, gt.numPairs(), a.store.c_str());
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
                  {"dataset", dataset},
                  {"config", {{"min_gap", a.min_gap}, {"top_k", a.top_k}, {"store", a.store},
                              {"threads", options.threads},
                              {"skip_bad_frames", a.skip_bad_frames}}},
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
