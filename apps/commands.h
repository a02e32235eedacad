#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "apps/data_options.h"
#include "datasets/image_file.h"

namespace ratvision::apps {

inline constexpr long long kMaxFrames = 1'000'000'000;        // bound of frame-count flags
inline constexpr long long kMaxPixelsLimit = 4'000'000'000;   // bound of --max-pixels

struct BenchArgs {
  DataArgs data;
  std::vector<std::string> presets;
  std::string config;
  std::vector<std::string> sequences;  // --sequence: presets with a sequence stage, or sequence option files
  size_t top_k = 25;
  size_t threads = 0;  // 0 = one per core
  std::string store = "fast";
  std::string out;
  bool all_presets = false;
  bool force = false, quiet = false;
};

struct SlamArgs {
  DataArgs data;
  std::vector<std::string> presets;
  std::string config;
  std::vector<std::string> backends;  // empty = every back end
  std::string odometry;               // empty = synthetic on the synthetic world, visual otherwise
  std::string slam_config, slam_preset, replay;
  std::string store = "fast";
  size_t threads = 0;  // 0 = one per core
  std::string out;
  bool force = false, quiet = false;
};

struct SynthArgs {
  std::string out, config;
  double gt_radius = 0.5;
  double gt_heading_deg = 45.0;
  size_t min_gap = 50;
  bool force = false, quiet = false;
};

struct DescribeArgs {
  std::string image, descriptor, preset, config, out;
  size_t max_pixels = datasets::kDefaultMaxPixels;  // largest image accepted
  bool force = false, quiet = false;
};

struct TableArgs {
  std::vector<std::string> folders, rows, metrics;
  std::string columns, style = "plain", format = "markdown", out;
  int digits = -1;  // -1: the style's default
  bool force = false, quiet = false, chance = false;
};

/// The data options of tune's held-out data: flags prefixed "eval-on-".
inline DataArgs heldOutDataArgs() {
  DataArgs a;
  a.prefix = "eval-on-";
  return a;
}

struct ReportArgs {
  std::vector<std::string> folders;
  std::string out;
  bool force = false, quiet = false;
};

struct TuneArgs {
  DataArgs data;
  std::string space, out, preset, config;
  std::string metric = "auc", mode, strategy = "grid", shard;
  size_t trials = 0;  // random: trials drawn
  uint64_t seed = 1;
  size_t jobs = 0;  // 0 = one per core
  std::string store = "fast";
  std::vector<std::string> merge_folders;  // `tune merge FOLDER...`
  DataArgs held_out = heldOutDataArgs();  // --eval-on-*: the data the top trials are scored on too
  size_t eval_top = 5;                      // trials scored on the held-out data
  bool quiet = false;
};

void addBenchCommand(CLI::App& app, BenchArgs& args);
void addDescribeCommand(CLI::App& app, DescribeArgs& args);
int runDescribe(const DescribeArgs& args);
void addSynthCommand(CLI::App& app, SynthArgs& args);
void addSlamCommand(CLI::App& app, SlamArgs& args);
int runSlam(const SlamArgs& args, const std::string& command_line);
/// `presets --quiet` is accepted as by every command; the listing is its output.
void addPresetsCommand(CLI::App& app, bool& quiet);
int runBench(const BenchArgs& args, const std::string& command_line);
int runSynth(const SynthArgs& args);
int runPresets();
void addTableCommand(CLI::App& app, TableArgs& args);
int runTable(const TableArgs& args);
void addReportCommand(CLI::App& app, ReportArgs& args);
int runReport(const ReportArgs& args);
void addTuneCommand(CLI::App& app, TuneArgs& args);
int runTune(const TuneArgs& args, const std::string& command_line);

}  // namespace ratvision::apps
