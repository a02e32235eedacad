#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <thread>

#include "apps/commands.h"
#include "apps/console.h"
#include "apps/data_options.h"
#include "apps/progress.h"
#include "common/error.h"
#include "common/file_io.h"
#include "common/output_folder.h"
#include "common/parallel.h"
#include "eval/run_folder.h"
#include "eval/slam_run.h"
#include "odometry/odometry_sources.h"
#include "odometry/visual_odometry.h"
#include "slam/backend.h"

namespace ratvision::apps {

void addSlamCommand(CLI::App& app, SlamArgs& a) {
  CLI::App* c = app.add_subcommand(
      "slam", "RatSLAM back end: descriptors x back ends (pose cells, Causal Update filter), experience maps, a run folder");
  addDataOptions(c, a.data, false);
  c->add_option("--preset", a.presets, "Built-in descriptor preset to run (repeatable; see `ratvision presets`)");
  c->add_option("--config", a.config, "Descriptor config JSON file {descriptor, options, source}");
  c->add_option("--backend", a.backends, "Back end: posecells or cuf (repeatable; default both)")
      ->check(CLI::IsMember(slam::backendNames()));
  c->add_option("--odometry", a.odometry,
                "Odometry: visual, synthetic (the synthetic world's exact motion) or a CSV file "
                "frame,vtrans,vrot or frame,x,y,theta (default: synthetic on the synthetic world, visual otherwise)");
  c->add_option("--slam-config", a.slam_config, "Back-end config JSON {source, odometry, posecells, cuf, experience_map}");
  c->add_option("--slam-preset", a.slam_preset, "Built-in back-end preset (see `ratvision presets`)");
  c->add_option("--replay", a.replay, "Replay a recorded back-end input CSV frame,template,vtrans,vrot (no images)");
  c->add_option("--store", a.store, "Template store path: fast (8-bit, SIMD) or exact (double)")
      ->capture_default_str()
      ->check(CLI::IsMember({"fast", "exact"}));
  c->add_option("--threads", a.threads, "Learning and back-end runs in parallel (0 = one per core); results do not depend on it")
      ->capture_default_str()
      ->check(integerIn(0, 256));
  c->add_option("--out", a.out, "Run folder (default runs/<date-time>)");
  c->add_flag("--force", a.force, "Replace an earlier RatVision run folder");
  c->add_flag("--quiet", a.quiet, "No progress output");
}

int runSlam(const SlamArgs& a, const std::string& command_line) {
  const bool replay = !a.replay.empty();
  if (replay) {
    if (!a.data.images.empty() || !a.data.video.empty() || !a.data.synth_config.empty() || a.data.skip_bad_frames)
      throwConfig("--replay needs no images: drop --images, --video, --synth-config and --skip-bad-frames");
    if (!a.presets.empty() || !a.config.empty()) throwConfig("--replay has no front end: drop --preset and --config");
    if (!a.odometry.empty()) throwConfig("--replay carries its odometry: drop --odometry");
    if (!a.data.gt.empty() && !a.data.gt_positions.empty()) throwConfig("give --gt or --gt-positions, not both");
  }
  const datasets::SynthOptions so = replay ? datasets::SynthOptions{} : checkDataArgs(a.data);
  const bool synthetic = !replay && a.data.images.empty() && a.data.video.empty();
  const std::string odometry = a.odometry.empty() ? (synthetic ? "synthetic" : "visual") : a.odometry;
  if (odometry == "synthetic" && !synthetic) throwConfig("--odometry synthetic works on the synthetic world only");
  if (!a.slam_config.empty() && !a.slam_preset.empty()) throwConfig("give --slam-config or --slam-preset, not both");
  eval::SlamSettings settings = !a.slam_config.empty() ? eval::loadSlamSettings(a.slam_config)
                                : !a.slam_preset.empty() ? eval::findSlamPreset(a.slam_preset)
                                                         : eval::parseSlamSettings(Json::object(), "defaults", "defaults");
  const bool noisy = settings.odometry_noise.vtrans_sigma > 0 || settings.odometry_noise.vrot_sigma > 0;
  if (replay && noisy) throwConfig(settings.where + ": odometry_noise: --replay carries its odometry; no noise is added to it");
  std::vector<std::string> backends = a.backends.empty() ? slam::backendNames() : a.backends;
  std::vector<eval::DescriptorSpec> specs = replay ? std::vector<eval::DescriptorSpec>{} : namedSpecs(a.presets, a.config);
  if (!replay && specs.empty()) specs = defaultSpecs();

  std::vector<std::filesystem::path> inputs = inputPaths(a.data);
  for (const std::string* p : {&a.config, &a.slam_config, &a.replay})
    if (!p->empty()) inputs.emplace_back(*p);
  OutputFolder out = a.out.empty() ? OutputFolder::unique("runs", timestamp("%Y%m%d-%H%M%S"), "slam", inputs)
                                   : OutputFolder(a.out, a.force, "slam", inputs);
  const double dt = 1.0 / settings.odometry.camera_hz;
  const size_t threads = a.threads > 0 ? a.threads : std::max(1u, std::thread::hardware_concurrency());
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<eval::SlamRun> runs;
  Json dataset;
  std::optional<std::vector<Pose2>> poses;
  std::vector<eval::BadFrame> bad_frames;  // skipped with --skip-bad-frames
  std::vector<std::pair<std::string, std::string>> skipped;  // descriptors that cannot run on the input, and why
  Progress progress(a.quiet);
  if (replay) {
    const std::vector<eval::ReplayRow> rows = eval::readReplayCsv(a.replay);
    datasets::GroundTruth gt(rows.size(), rows.size());
    dataset = {{"posing", "one_sequence"}, {"source", a.replay}, {"replay", true}};
    const bool scored = !a.data.gt.empty() || !a.data.gt_positions.empty();
    if (scored) {
      FileGroundTruth g = fileGroundTruth(a.data, rows.size(), a.quiet, "slam");
      gt = std::move(g.gt);
      poses = std::move(g.poses);
      dataset["ground_truth"] = g.description;
    }
    runs.resize(backends.size());
    parallelFor(backends.size(), threads, [&](size_t b) {
      eval::SlamRun run = eval::runBackend(rows, backends[b], settings, dt, a.data.min_gap, a.replay);
      run.label = "replay";
      run.map = eval::evaluateMap(run, gt, a.data.min_gap, poses ? &*poses : nullptr);
      run.map.scored = scored;
      runs[b] = std::move(run);
    });
  } else {
    LoadedData data = loadData(a.data, so, a.quiet, "slam");
    dataset = data.dataset;
    poses = data.poses;
    std::vector<odometry::OdometryStep> odo;
    std::unique_ptr<odometry::VisualOdometry> vo;
    if (odometry == "synthetic") {
      odo = odometry::fromPoses(*data.poses, dt);
    } else if (odometry == "visual") {
      vo = std::make_unique<odometry::VisualOdometry>(settings.odometry, settings.where + ": odometry");
      odo.resize(data.ref->size());
    } else {
      odo = odometry::loadOdometryCsv(odometry, data.ref->size(), settings.odometry.camera_hz);
    }
    dataset["odometry"] = odometry;
    const eval::Posing posing = posingOf(data, a.data.min_gap);
    eval::BenchmarkOptions options;
    options.store_path = matching::parseStorePath(a.store);
    options.threads = threads;
    options.retrieval = false;
    options.skip_bad_frames = a.data.skip_bad_frames;
    if (vo) options.frame_observer = [&](size_t f, const cv::Mat& image) { odo[f] = vo->step(image); };
    const eval::BenchmarkResult front = eval::runBenchmark(
        specs, posing, options, [&](const std::string& s, size_t d, size_t n) { progress.update(s, d, n); });
    bad_frames = front.bad_frames;
    if (noisy) odo = odometry::addNoise(odo, settings.odometry_noise);
    // One back-end run per (descriptor, back end), in that order.
    std::vector<const eval::DescriptorResult*> fronts;
    std::vector<std::vector<eval::ReplayRow>> rows;
    for (const auto& r : front.runs) {
      if (!r.skipped.empty()) {
        skipped.push_back({r.spec.label, r.skipped});
        continue;
      }
      fronts.push_back(&r);
      rows.push_back(eval::replayRows(r.events, odo));
    }
    runs.resize(fronts.size() * backends.size());
    std::mutex progress_mutex;
    size_t done = 0;
    parallelFor(runs.size(), threads, [&](size_t k) {
      const eval::DescriptorResult& r = *fronts[k / backends.size()];
      eval::SlamRun run = eval::runBackend(rows[k / backends.size()], backends[k % backends.size()], settings, dt,
                                           a.data.min_gap);
      run.label = r.spec.label;
      run.preset = r.spec.preset;
      run.front_end = r.learning;
      run.map = eval::evaluateMap(run, data.gt, a.data.min_gap, poses ? &*poses : nullptr);
      runs[k] = std::move(run);
      std::lock_guard<std::mutex> lock(progress_mutex);
      progress.update("back ends", ++done, runs.size());
    });
  }
  progress.finish();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  Json context = {{"command_line", command_line},
                  {"created", timestamp("%Y-%m-%dT%H:%M:%S%z")},
                  {"software", softwareJson()},
                  {"dataset", dataset},
                  {"config", {{"min_gap", a.data.min_gap},
                              {"store", a.store},
                              {"skip_bad_frames", a.data.skip_bad_frames},
                              {"backends", backends},
                              {"slam_settings", settings.toJson()},
                              {"camera_hz", 1.0 / dt}}},
                  {"bad_frames", eval::badFramesJson(bad_frames)},
                  {"total_seconds", seconds}};
  // As `bench` reports them: a row in the table and the reason in results.json.
  Json skipped_json = Json::array();
  for (const auto& [label, why] : skipped) skipped_json.push_back({{"descriptor", label}, {"skipped", why}});
  context["skipped"] = skipped_json;
  std::string table = eval::formatSlamTable(runs);
  for (const auto& [label, why] : skipped) {
    char line[512];
    std::snprintf(line, sizeof line, "%-24s skipped: %s\n", label.c_str(), why.c_str());
    table += line;
  }
  std::fputs(table.c_str(), stdout);
  eval::writeSlamRunFolder(runs, context, poses ? &*poses : nullptr, out.path());
  out.commit();
  if (!bad_frames.empty() && !a.quiet)
    std::fprintf(userErr(), "skipped %zu undecodable frames (listed in results.json)\n", bad_frames.size());
  if (!a.quiet) std::fprintf(userErr(), "wrote %s (%.1f s)\n", out.target().c_str(), seconds);
  return 0;
}

}  // namespace ratvision::apps
