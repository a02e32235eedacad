#pragma once

// The dataset options that `bench` and `slam` share: which frames (the
// synthetic world by default, an image folder, a video, or two traversals
// for `bench`) and their ground truth.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "common/options.h"
#include "common/types.h"
#include "datasets/ground_truth.h"
#include "datasets/image_file.h"
#include "datasets/sequence.h"
#include "datasets/synthetic_world.h"

namespace ratvision::apps {

struct DataArgs {
  std::string ref, query, images, video;
  std::string gt, gt_positions;
  double gt_radius = -1.0;       // metres; -1 = 1.0 for files, 0.5 for the synthetic world
  double gt_heading_deg = 45.0;  // heading tolerance when poses carry theta; -1 = ignore
  std::string synth_config;
  size_t min_gap = 50;
  size_t max_pixels = datasets::kDefaultMaxPixels;  // largest frame accepted
};

/// Adds the data flags to a command; `two_traversals` adds --ref/--query.
void addDataOptions(CLI::App* command, DataArgs& args, bool two_traversals);

/// Checks the combination of data flags and reads --synth-config (config
/// errors, before anything is made or loaded).
datasets::SynthOptions checkDataArgs(const DataArgs& args);

struct LoadedData {
  std::unique_ptr<datasets::Sequence> ref, query;  // query only for two traversals
  datasets::GroundTruth gt;
  Json dataset;                          // results.json's "dataset"
  std::optional<std::vector<Pose2>> poses;  // ground-truth poses per frame when known (synthetic, --gt-positions)
  bool synthetic = false;
};

/// Opens the frames and reads or derives the ground truth; `command` names
/// the command in warnings (printed unless quiet).
LoadedData loadData(const DataArgs& args, const datasets::SynthOptions& synth, bool quiet, const char* command);

}  // namespace ratvision::apps
