#pragma once

// What `bench` and `slam` share: the dataset options (which frames: the
// synthetic world by default, an image folder, a video, or two traversals
// for `bench`; and their ground truth), the descriptor runs to make, and
// the context of results.json.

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
#include "descriptors/presets.h"
#include "eval/benchmark.h"

namespace ratvision::apps {

struct DataArgs {
  std::string ref, query, images, video;
  std::string gt, gt_positions;
  std::string berton;                               // Berton's layout: DIR/database, DIR/queries, @utm@ names
  std::string gt_positions_ref, gt_positions_query;  // two traversals' positions CSVs
  std::string gt_ref_revisits;  // two traversals: revisits inside the reference traversal (later,earlier[,hard])
  double gt_radius = -1.0;  // metres; -1 = 1.0 for one sequence's positions, 25 for two traversals, 0.5 synthetic
  double gt_heading_deg = 45.0;  // heading tolerance when poses carry theta; -1 = ignore
  std::string synth_config;
  size_t min_gap = 50;
  size_t max_pixels = datasets::kDefaultMaxPixels;  // largest frame accepted
  bool skip_bad_frames = false;                     // skip undecodable frames instead of failing
  std::string frames;  // "A:B" or "A:": only frames [A, B) of each sequence ("" = all)
  std::string name;    // the dataset's name in tables ("" = derived from its folders)
  std::string prefix;  // the flags' prefix after "--" ("eval-on-" for tune's held-out data), in messages too
};

/// Adds the data flags to a command, each named "--" + args.prefix + name;
/// `two_traversals` adds --ref/--query and --frames (bench, tune).
void addDataOptions(CLI::App* command, DataArgs& args, bool two_traversals);

/// The files and folders the data options read (frames, ground truth,
/// positions, synth config), for the check that no output overlaps them.
std::vector<std::filesystem::path> inputPaths(const DataArgs& args);

/// Whether any flag of the data options sets where the frames come from
/// (ref, query, images, video or synth-config).
bool givesSource(const DataArgs& args);

/// Checks the combination of data flags and reads --synth-config (config
/// errors, before anything is made or loaded).
datasets::SynthOptions checkDataArgs(const DataArgs& args);

struct LoadedData {
  std::unique_ptr<datasets::Sequence> ref, query;  // query only for two traversals
  datasets::GroundTruth gt;
  Json dataset;                          // results.json's "dataset"
  std::optional<std::vector<Pose2>> poses;  // ground-truth poses per frame when known (synthetic, --gt-positions)
  std::optional<datasets::GroundTruth> ref_revisits;  // --gt-ref-revisits
  bool synthetic = false;
};

/// How runBenchmark poses the loaded data: its sequences, ground truth,
/// reference revisits and the rows the gap dropped, at min_gap.
eval::Posing posingOf(const LoadedData& data, size_t min_gap);

/// One sequence's ground truth from --gt (a revisit list) or, when that is
/// empty, --gt-positions, for num_frames frames; `command` names the command
/// in the warning about rows within the gap (printed unless quiet).
struct FileGroundTruth {
  datasets::GroundTruth gt;
  std::optional<std::vector<Pose2>> poses;  // with --gt-positions
  Json description;                         // results.json's "dataset.ground_truth"
};
FileGroundTruth fileGroundTruth(const DataArgs& args, size_t num_frames, bool quiet, const char* command);

/// Opens the frames and reads or derives the ground truth; `command` names
/// the command in warnings (printed unless quiet).
LoadedData loadData(const DataArgs& args, const datasets::SynthOptions& synth, bool quiet, const char* command);

/// The descriptor runs of --preset (repeatable) and --config, each checked
/// (config errors name the preset or file).
std::vector<eval::DescriptorSpec> namedSpecs(const std::vector<std::string>& presets, const std::string& config);
/// A built-in preset or config file as a descriptor run.
eval::DescriptorSpec specOf(const descriptors::Preset& preset);
/// Every descriptor's defaults, marked optional (skipped when they do not fit the images).
std::vector<eval::DescriptorSpec> defaultSpecs();

/// A sequence stage of --sequence: a preset's (name = the preset) or a
/// file's (name = its stem, where = its path).
struct NamedSequence {
  std::string name;
  std::string where;
  Json options;
  bool file = false;
};
/// The sequence stages of --sequence, each checked: a name is a preset that
/// has one, anything else a JSON file of sequence options.
std::vector<NamedSequence> namedSequences(const std::vector<std::string>& values);
/// The runs, and after each dense one without a sequence stage the same run
/// with each sequence stage (labelled LABEL+NAME).
std::vector<eval::DescriptorSpec> withSequences(const std::vector<eval::DescriptorSpec>& specs,
                                                const std::vector<NamedSequence>& sequences);

/// Local time in strftime's format.
std::string timestamp(const char* format);
/// results.json's "software": versions and the SAD kernel.
Json softwareJson();

}  // namespace ratvision::apps
