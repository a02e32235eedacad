#pragma once

// One benchmark run: every frame through every descriptor, the template
// store driven in retrieval and in learning mode, metrics against ground
// truth. Pure computation: writing files is eval/run_folder.h.

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "common/options.h"
#include "datasets/ground_truth.h"
#include "datasets/sequence.h"
#include "eval/metrics.h"
#include "matching/match.h"
#include "matching/store.h"

namespace ratvision::eval {

/// A descriptor configuration to run: a preset, a config file or defaults.
struct DescriptorSpec {
  std::string label;       // name in tables and plots (the preset name, or the descriptor's)
  std::string preset;      // preset name, empty if none
  std::string source;      // paper or dataset the values come from
  std::string descriptor;  // descriptor name for Descriptor::create
  Json options = Json::object();
  /// Defaults run on whatever data is given: when they do not fit the
  /// images they are reported as skipped; an explicit preset or config that
  /// does not fit is an error.
  bool optional = false;
  std::string where;  // config file or preset that set the options, named in errors; empty for defaults
  Json sequence = nullptr;  // the sequence stage's options, null: single-image retrieval (docs/sequence.md)
  std::string sequence_where;  // names the sequence options in errors (default: where + ": sequence")
};

/// How the benchmark is posed.
struct Posing {
  /// Two traversals (queries matched against all references) when `query`
  /// is set; otherwise one sequence `ref` matched against its own past.
  datasets::Sequence* ref = nullptr;
  datasets::Sequence* query = nullptr;
  /// Two traversals: (query, ref) pairs; one sequence: (later, earlier).
  const datasets::GroundTruth* gt = nullptr;
  size_t min_gap = 50;  // frames; a frame is compared with frames before t - min_gap
  size_t dropped_by_gap = 0;  // ground-truth rows left out of gt because they lie within the gap
  /// Two traversals: revisits inside the reference traversal (later, earlier
  /// reference frame). Without them the reference traversal's learning-mode
  /// claims are counted apart (reference_claims); with them they are scored.
  const datasets::GroundTruth* ref_revisits = nullptr;
  bool twoTraversals() const { return query != nullptr; }
};

struct DescriptorResult;

struct BenchmarkOptions {
  /// Matches kept per query besides those on soft-only pairs: the store is
  /// asked for top_k + maxSoftOnlyRefs(gt), so that top_k remain when the
  /// metrics set the soft-only ones aside.
  size_t top_k = 25;
  matching::StorePath store_path = matching::StorePath::kFast;
  bool skip_bad_frames = false;       // skip undecodable frames instead of failing
  size_t max_matrix_frames = 4000;    // keep the distance matrix up to this many queries x refs
  size_t threads = 1;                 // retrieval and learning tasks run in parallel (each on one thread)
  bool retrieval = true;              // false: learning mode only (what `slam` needs)
  /// Called with every decoded frame, in order (its index in the
  /// learning-mode sequence, refs first), before it is described; `slam`
  /// computes visual odometry here so that each frame is decoded once.
  std::function<void(size_t frame, const cv::Mat& image)> frame_observer;
  /// Called once per run that ran, as soon as its results are complete
  /// (from a worker thread, one call at a time), with its index in the
  /// specs; `tune` appends each finished trial to its log here.
  std::function<void(size_t run, const DescriptorResult& result)> run_done;
};

struct Timings {
  double describe_ms_per_frame = 0.0;
  double retrieval_ms_per_query = 0.0;
  double learning_ms_per_frame = 0.0;
};

/// Everything one descriptor produced.
struct DescriptorResult {
  DescriptorSpec spec;
  Json resolved_options;
  Json resolved_sequence = nullptr;  // every option of the sequence stage, null without one
  std::string skipped;  // non-empty: why this descriptor could not run on the input
  std::vector<matching::QueryMatches> matches;  // retrieval
  RetrievalMetrics retrieval;
  std::vector<matching::LearningEvent> events;  // learning
  LearningMetrics learning;
  cv::Mat1f distances;  // queries x refs, NaN where not eligible or not computed; empty if too large
  size_t blank_frames = 0;  // frames with no visual input (the reserved blank template)
  Timings timings;
};

struct BadFrame {
  size_t frame = 0;  // index in the learning-mode sequence (refs first)
  std::string message;
};

struct BenchmarkResult {
  std::vector<DescriptorResult> runs;
  std::vector<BadFrame> bad_frames;
  size_t num_refs = 0, num_queries = 0;
  size_t min_gap = 0;         // the posing's
  bool two_traversals = false;  // the posing's
  size_t gt_pairs = 0;        // ground-truth pairs scored (hard and soft)
  size_t dropped_by_gap = 0;  // ground-truth rows within the gap, never compared
  double decode_ms_per_frame = 0.0;
};

/// Reports progress: stage name, items done, items in all.
using ProgressFn = std::function<void(const std::string& stage, size_t done, size_t total)>;

/// Runs every descriptor over the posed data.
BenchmarkResult runBenchmark(const std::vector<DescriptorSpec>& specs, const Posing& posing,
                             const BenchmarkOptions& options, const ProgressFn& progress = {});

}  // namespace ratvision::eval
