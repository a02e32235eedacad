#include "eval/benchmark.h"

#include <algorithm>
#include <atomic>
#include <mutex>
#include <thread>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <optional>

#include "common/error.h"
#include "common/parallel.h"
#include "descriptors/descriptor.h"
#include "matching/local_view.h"
#include "matching/sequence.h"
#include "matching/template_store.h"

namespace ratvision::eval {
namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

using Values = std::vector<std::optional<descriptors::DescriptorValue>>;  // per frame, refs first

struct ActiveRun {
  std::unique_ptr<descriptors::Descriptor> descriptor;
  size_t group = 0;             // the describe group whose values it uses
  size_t retrieval_from = 0;    // the run whose retrieval it reuses (itself: it runs its own)
  std::vector<bool> blank;      // per frame: no visual input (by its own isBlank)
  std::optional<matching::SequenceOptions> sequence;  // retrieval by sequences (matching/sequence.h)
  std::string sequence_where;   // names the sequence options in errors
};

// Runs whose options differ only in matching keys (Descriptor::matchingKeys)
// compute the same values: one descriptor computes them for all.
struct DescribeGroup {
  size_t first = 0;  // the run whose descriptor computes the values
  Values values;
  double describe_ms = 0.0;
  size_t described = 0;
  std::atomic<int> tasks_left{0};  // the values are freed when the group's last task ends
};

// The descriptor's name and resolved options without `dropped`: runs with
// the same key compute (or retrieve) the same.
std::string keyWithout(const descriptors::Descriptor& d, const std::vector<std::string>& dropped) {
  Json options = d.options();
  for (const auto& k : dropped) options.erase(k);
  return d.name() + " " + options.dump();
}

// The threshold a run's retrieval is scored at: its sequence stage's, or its descriptor's.
double thresholdOf(const ActiveRun& run) {
  return run.sequence ? run.sequence->threshold : run.descriptor->matchThreshold();
}

// Retrieval by sequences: the exact distance of every query to every
// eligible reference frame, column by column into the sequence stage. A
// reference frame without a value (undecodable) is as far as the column's
// farthest; a blank or undecodable query claims nothing.
void runSequenceRetrieval(const ActiveRun& run, const Values& values, DescriptorResult& out, const Posing& posing,
                          const matching::Store& store, const std::vector<uint32_t>& entry_frame, size_t k,
                          const ProgressFn& progress) {
  const auto* dense = dynamic_cast<const matching::TemplateStore*>(&store);
  if (!dense) {
    throwConfig(run.sequence_where + ": sequence matching needs a dense descriptor; '" + run.descriptor->name() +
                "' compares feature sets");
  }
  const size_t n_ref = posing.ref->size();
  const size_t q_begin = posing.twoTraversals() ? n_ref : 0;
  const size_t n_queries = values.size() - q_begin;
  const matching::SequencePosing sp{posing.twoTraversals() ? n_ref : values.size(), n_queries,
                                    !posing.twoTraversals(), posing.min_gap};
  matching::SequenceMatcher matcher(*run.sequence, sp, k, run.sequence_where);
  std::vector<double> column;
  for (size_t qi = 0; qi < n_queries; ++qi) {
    const size_t f = q_begin + qi;
    if (progress && qi % 64 == 0) progress(out.spec.label + ": sequences", qi, n_queries);
    const size_t rows = sp.rowsOf(qi);
    column.assign(rows, std::numeric_limits<double>::quiet_NaN());
    if (values[f] && !run.blank[f]) {
      const auto entries_end = static_cast<uint32_t>(
          std::lower_bound(entry_frame.begin(), entry_frame.end(), rows) - entry_frame.begin());
      const matching::PreparedQuery q = dense->prepare(std::get<descriptors::DenseDescriptor>(*values[f]));
      for (const matching::Match& m : dense->compareAll(q, entries_end)) {
        column[entry_frame[m.id]] = m.error;
        if (!out.distances.empty()) out.distances(static_cast<int>(qi), static_cast<int>(entry_frame[m.id])) = static_cast<float>(m.error);
      }
    }
    double far = 0.0;
    for (double x : column)
      if (!std::isnan(x)) far = std::max(far, x);
    for (double& x : column)
      if (std::isnan(x)) x = far;
    matcher.addColumn(column);
  }
  std::vector<matching::SequenceMatch> found = matcher.finish();
  for (size_t qi = 0; qi < n_queries; ++qi) {
    const size_t f = q_begin + qi;
    if (!values[f] || run.blank[f]) found[qi].matches.best.clear();  // a blank query claims nothing
    out.matches.push_back(std::move(found[qi].matches));
  }
}

// Retrieval: each query against the eligible entries of one store.
void runRetrieval(const ActiveRun& run, const Values& values, DescriptorResult& out, const Posing& posing,
                  const BenchmarkOptions& options, const ProgressFn& progress) {
  const size_t n_ref = posing.ref->size();
  const size_t n_all = values.size();
  const std::unique_ptr<matching::Store> store = matching::createStore(*run.descriptor, options.store_path);
  // Store entries are the reference frames (two traversals) or all frames.
  const size_t n_entries_frames = posing.twoTraversals() ? n_ref : n_all;
  std::vector<uint32_t> entry_frame;
  for (size_t f = 0; f < n_entries_frames; ++f) {
    if (!values[f]) continue;
    store->add(*values[f]);
    entry_frame.push_back(static_cast<uint32_t>(f));
  }
  const size_t q_begin = posing.twoTraversals() ? n_ref : 0;
  const size_t n_queries = n_all - q_begin;
  const bool keep_matrix = n_queries <= options.max_matrix_frames &&
                           n_entries_frames <= options.max_matrix_frames;
  if (keep_matrix) {
    out.distances = cv::Mat1f(static_cast<int>(n_queries), static_cast<int>(n_entries_frames),
                              std::numeric_limits<float>::quiet_NaN());
  }
  const size_t soft_extra = maxSoftOnlyRefs(*posing.gt);  // matches the metrics set aside
  auto t0 = Clock::now();
  size_t timed = 0;
  if (run.sequence) {
    runSequenceRetrieval(run, values, out, posing, *store, entry_frame, options.top_k + soft_extra, progress);
    out.timings.retrieval_ms_per_query = msSince(t0) / static_cast<double>(std::max<size_t>(1, n_queries));
    out.retrieval = evaluateRetrieval(out.matches, *posing.gt, thresholdOf(run), options.top_k);
    return;
  }
  for (size_t qi = 0; qi < n_queries; ++qi) {
    const size_t f = q_begin + qi;
    if (progress && qi % 64 == 0) progress(out.spec.label + ": retrieval", qi, n_queries);
    if (!values[f]) continue;  // undecodable
    matching::QueryMatches qm;
    qm.query = static_cast<uint32_t>(qi);
    size_t ref_end = posing.twoTraversals() ? n_ref : (f > posing.min_gap ? f - posing.min_gap : 0);
    qm.ref_end = static_cast<uint32_t>(ref_end);
    const auto entries_end = static_cast<uint32_t>(
        std::lower_bound(entry_frame.begin(), entry_frame.end(), ref_end) - entry_frame.begin());
    if (entries_end > 0 && !run.blank[f]) {  // a blank query claims nothing
      std::vector<matching::Match> all;
      qm.best = store->best(*values[f], entries_end, options.top_k + soft_extra, keep_matrix ? &all : nullptr);
      for (auto& m : qm.best) m.id = entry_frame[m.id];
      for (const auto& m : all) {
        out.distances(static_cast<int>(qi), static_cast<int>(entry_frame[m.id])) = static_cast<float>(m.error);
      }
      ++timed;
    }
    out.matches.push_back(std::move(qm));
  }
  out.timings.retrieval_ms_per_query = timed ? msSince(t0) / static_cast<double>(timed) : 0.0;
  out.retrieval = evaluateRetrieval(out.matches, *posing.gt, run.descriptor->matchThreshold(), options.top_k);
}

// Learning: RatSLAM local view cells over the whole sequence, refs first.
// The reference traversal of two traversals is frames [0, reference_frames):
// its claims are counted apart (evaluateLearning).
void runLearning(const ActiveRun& run, const Values& values, DescriptorResult& out, const BenchmarkOptions& options,
                 const datasets::GroundTruth& gt, size_t min_gap, size_t reference_frames,
                 const ProgressFn& progress) {
  const std::unique_ptr<matching::Store> store = matching::createStore(*run.descriptor, options.store_path);
  matching::LocalViewCells cells(*store, run.descriptor->matchThreshold(), run.descriptor->learningRules());
  auto t0 = Clock::now();
  size_t timed = 0;
  for (size_t f = 0; f < values.size(); ++f) {
    if (progress && f % 64 == 0) progress(out.spec.label + ": learning", f, values.size());
    if (!values[f]) continue;
    out.events.push_back(cells.observe(*values[f], static_cast<uint32_t>(f), run.blank[f]));
    ++timed;
  }
  out.timings.learning_ms_per_frame = timed ? msSince(t0) / static_cast<double>(timed) : 0.0;
  out.learning = evaluateLearning(out.events, gt, min_gap, nullptr, reference_frames);
}

}  // namespace

BenchmarkResult runBenchmark(const std::vector<DescriptorSpec>& specs, const Posing& posing,
                             const BenchmarkOptions& options, const ProgressFn& progress) {
  if (!posing.ref || !posing.gt) throwConfig("benchmark: no sequence or ground truth given");
  BenchmarkResult result;
  result.num_refs = posing.ref->size();
  result.num_queries = posing.twoTraversals() ? posing.query->size() : posing.ref->size();
  result.min_gap = posing.min_gap;
  result.two_traversals = posing.twoTraversals();
  result.gt_pairs = posing.gt->numPairs();
  result.dropped_by_gap = posing.dropped_by_gap;
  const size_t n_ref = posing.ref->size();
  const size_t n_all = n_ref + (posing.twoTraversals() ? posing.query->size() : 0);
  auto frameAt = [&](size_t f) { return f < n_ref ? posing.ref->frame(f) : posing.query->frame(f - n_ref); };
  auto locationAt = [&](size_t f) {
    return f < n_ref ? posing.ref->frameLocation(f) : posing.query->frameLocation(f - n_ref);
  };

  std::vector<ActiveRun> runs(specs.size());
  result.runs.resize(specs.size());
  for (size_t i = 0; i < specs.size(); ++i) {
    result.runs[i].spec = specs[i];
    runs[i].descriptor = descriptors::Descriptor::create(specs[i].descriptor, specs[i].options, specs[i].where);
    result.runs[i].resolved_options = runs[i].descriptor->options();
    if (!specs[i].sequence.is_null()) {
      runs[i].sequence_where = !specs[i].sequence_where.empty() ? specs[i].sequence_where
                               : (specs[i].where.empty() ? specs[i].label : specs[i].where) + ": sequence";
      runs[i].sequence = optionsFromJson<matching::SequenceOptions>(specs[i].sequence, runs[i].sequence_where);
      result.runs[i].resolved_sequence = optionsToJson(*runs[i].sequence);
    }
    runs[i].blank.resize(n_all, false);
  }
  // Which runs share values and retrieval, among those that fit the images
  // (decided at the first decoded frame).
  std::vector<std::unique_ptr<DescribeGroup>> groups;
  auto formGroups = [&] {
    std::map<std::string, size_t> group_of, retrieval_of;  // key -> its group / the run that retrieves
    for (size_t i = 0; i < runs.size(); ++i) {
      if (!result.runs[i].skipped.empty()) continue;
      const descriptors::Descriptor& d = *runs[i].descriptor;
      const auto [g, new_group] = group_of.emplace(keyWithout(d, d.matchingKeys()), groups.size());
      runs[i].group = g->second;
      if (new_group) {
        groups.push_back(std::make_unique<DescribeGroup>());
        groups.back()->first = i;
        groups.back()->values.resize(n_all);
      }
      const std::string key = keyWithout(d, {d.thresholdKey()}) + " " + result.runs[i].resolved_sequence.dump();
      runs[i].retrieval_from = retrieval_of.emplace(key, i).first->second;
    }
  };

  // Decode each frame once and describe it once per group.
  cv::Size size;
  double decode_ms = 0.0;
  for (size_t f = 0; f < n_all; ++f) {
    if (progress && f % 64 == 0) progress("describing frames", f, n_all);
    cv::Mat image;
    auto t0 = Clock::now();
    try {
      image = frameAt(f);
    } catch (const Error& e) {
      if (!options.skip_bad_frames || e.kind() != ErrorKind::kInput) throw;
      result.bad_frames.push_back({f, e.what()});
      continue;
    }
    decode_ms += msSince(t0);
    if (options.frame_observer) options.frame_observer(f, image);
    if (size.empty()) {
      size = image.size();
      for (size_t i = 0; i < runs.size(); ++i) {
        try {
          runs[i].descriptor->checkImageSize(size);
        } catch (const Error& e) {
          if (!specs[i].optional) throw;
          result.runs[i].skipped = e.what();
        }
      }
      formGroups();
    } else if (image.size() != size) {
      throwInput(locationAt(f) + ": image is " + std::to_string(image.cols) + "x" +
                 std::to_string(image.rows) + ", the first frame is " + std::to_string(size.width) +
                 "x" + std::to_string(size.height));
    }
    for (auto& g : groups) {
      auto t1 = Clock::now();
      g->values[f] = runs[g->first].descriptor->compute(image);
      g->describe_ms += msSince(t1);
      ++g->described;
    }
    for (size_t i = 0; i < runs.size(); ++i) {
      if (result.runs[i].skipped.empty()) runs[i].blank[f] = runs[i].descriptor->isBlank(*groups[runs[i].group]->values[f]);
    }
  }
  if (size.empty()) throwInput(posing.ref->source() + ": no frame could be decoded");
  result.decode_ms_per_frame = decode_ms / static_cast<double>(n_all - result.bad_frames.size());

  datasets::GroundTruth learning_gt = posing.twoTraversals() ? posing.gt->asOneSequence() : *posing.gt;
  if (posing.twoTraversals() && posing.ref_revisits) {
    const datasets::GroundTruth& rr = *posing.ref_revisits;
    if (rr.numQueries() != n_ref) throwInput("reference revisits: " + std::to_string(rr.numQueries()) + " frames, the reference traversal has " + std::to_string(n_ref));
    for (uint32_t t = 0; t < rr.numQueries(); ++t)
      for (uint32_t r : rr.refsOf(t)) learning_gt.add(t, r, rr.isHard(t, r));
  }
  const size_t reference_frames = posing.twoTraversals() && !posing.ref_revisits ? n_ref : 0;
  // Retrieval (once per run that others reuse) and learning of every run are
  // independent tasks (each has its own store): worker threads take the
  // next task when they finish one.
  std::mutex progress_mutex;
  const ProgressFn locked_progress = [&](const std::string& stage, size_t done, size_t total) {
    if (!progress) return;
    std::lock_guard<std::mutex> lock(progress_mutex);
    progress(stage, done, total);
  };
  struct Task {
    size_t run;
    bool retrieval;
  };
  std::vector<Task> tasks;
  for (size_t i = 0; i < runs.size(); ++i) {
    DescriptorResult& out = result.runs[i];
    if (!out.skipped.empty()) continue;
    const DescribeGroup& g = *groups[runs[i].group];
    out.timings.describe_ms_per_frame = g.describe_ms / static_cast<double>(g.described);
    out.blank_frames = static_cast<size_t>(std::count(runs[i].blank.begin(), runs[i].blank.end(), true));
    if (options.retrieval && runs[i].retrieval_from == i) tasks.push_back({i, true});
    tasks.push_back({i, false});
  }
  for (const Task& t : tasks) ++groups[runs[t.run].group]->tasks_left;
  // A run is complete when its learning and its retrieval (its own, or the
  // one it reuses, scored at its own threshold) are done.
  std::vector<std::atomic<int>> parts_left(runs.size());
  for (size_t i = 0; i < runs.size(); ++i) parts_left[i] = options.retrieval ? 2 : 1;
  std::mutex done_mutex;
  auto partDone = [&](size_t i) {
    if (--parts_left[i] != 0 || !options.run_done) return;
    std::lock_guard<std::mutex> lock(done_mutex);
    options.run_done(i, result.runs[i]);
  };
  parallelFor(tasks.size(), options.threads, [&](size_t k) {
    const size_t i = tasks[k].run;
    DescribeGroup& g = *groups[runs[i].group];
    if (tasks[k].retrieval) {
      runRetrieval(runs[i], g.values, result.runs[i], posing, options, locked_progress);
      // Runs that differ from this one only in the threshold have its
      // matches, scored at their own threshold.
      for (size_t m = 0; m < runs.size(); ++m) {
        if (m == i || runs[m].retrieval_from != i || !result.runs[m].skipped.empty()) continue;
        DescriptorResult& out = result.runs[m];
        out.matches = result.runs[i].matches;
        out.distances = result.runs[i].distances;
        out.timings.retrieval_ms_per_query = result.runs[i].timings.retrieval_ms_per_query;
        out.retrieval =
            evaluateRetrieval(out.matches, *posing.gt, thresholdOf(runs[m]), options.top_k);
        partDone(m);
      }
    } else {
      runLearning(runs[i], g.values, result.runs[i], options, learning_gt, posing.min_gap,
                  reference_frames, locked_progress);
    }
    partDone(i);
    if (--g.tasks_left == 0) Values().swap(g.values);  // free the descriptors once the group is done
  });
  if (progress) progress("done", 1, 1);
  return result;
}

}  // namespace ratvision::eval
