#include <cstdio>
#include <filesystem>
#include <numbers>

#include "apps/commands.h"
#include "apps/console.h"
#include "common/error.h"
#include "common/file_io.h"
#include "common/output_folder.h"
#include "datasets/ground_truth.h"
#include "datasets/synthetic_world.h"
#include "descriptors/presets.h"
#include "eval/slam_run.h"

namespace ratvision::apps {
namespace fs = std::filesystem;

void addSynthCommand(CLI::App& app, SynthArgs& a) {
  CLI::App* c = app.add_subcommand(
      "synth", "Write the synthetic world: frame PNGs, poses.csv and ground_truth.csv (one sequence)");
  c->add_option("--out", a.out, "Output folder")->required();
  c->add_option("--config", a.config, "Synthetic world options JSON");
  c->add_option("--gt-radius", a.gt_radius, "Revisit radius, metres")->capture_default_str()->check(positiveNumber(1e6));
  c->add_option("--gt-heading-deg", a.gt_heading_deg, "Revisit heading tolerance, degrees (-1 = ignore)")
      ->capture_default_str()
      ->check(headingDegrees());
  c->add_option("--min-gap", a.min_gap, "Minimum frame gap of a revisit")
      ->capture_default_str()
      ->check(integerIn(0, kMaxFrames));
  c->add_flag("--force", a.force, "Replace an earlier RatVision output folder");
  c->add_flag("--quiet", a.quiet, "No status output");
}

int runSynth(const SynthArgs& a) {
  std::vector<std::filesystem::path> inputs;
  if (!a.config.empty()) inputs.emplace_back(a.config);
  OutputFolder out(a.out, a.force, "synth", inputs);
  datasets::SynthOptions options;
  if (!a.config.empty()) options = optionsFromJson<datasets::SynthOptions>(readJsonFile(a.config), a.config);
  datasets::SyntheticWorld world(options);
  const double heading = a.gt_heading_deg < 0 ? -1.0 : a.gt_heading_deg * std::numbers::pi / 180.0;
  const datasets::GroundTruth gt = datasets::revisitsFromPoses(world.poses(), a.gt_radius, a.min_gap, heading);
  datasets::requireReachablePairs(gt, a.min_gap, "synthetic poses");

  datasets::writeSyntheticDataset(world, out.path());
  std::string csv = "query,ref\n";
  for (size_t q = 0; q < gt.numQueries(); ++q)
    for (uint32_t r : gt.refsOf(static_cast<uint32_t>(q))) csv += std::to_string(q) + "," + std::to_string(r) + "\n";
  writeFileAtomic(out.path() / "ground_truth.csv", csv);
  writeFileAtomic(out.path() / "synth.json", optionsToJson(options).dump(2) + "\n");
  out.commit();
  if (!a.quiet)
    std::printf("wrote %zu frames, poses.csv and ground_truth.csv (%zu pairs) to %s\n", world.size(),
              gt.numPairs(), out.target().c_str());
  return 0;
}

void addPresetsCommand(CLI::App& app, bool& quiet) {
  app.add_subcommand("presets", "List the built-in descriptor presets and their sources")
      ->add_flag("--quiet", quiet, "No status output (the listing is still printed)");
}

int runPresets() {
  for (const auto& p : descriptors::builtinPresets()) {
    std::printf("%-26s %-18s %s\n", p.name.c_str(), p.descriptor.c_str(), p.source.c_str());
  }
  std::printf("\nback-end presets (slam --slam-preset):\n");
  for (const auto& p : eval::builtinSlamPresets()) std::printf("%-26s %s\n", p.name.c_str(), p.source.c_str());
  return 0;
}

}  // namespace ratvision::apps
