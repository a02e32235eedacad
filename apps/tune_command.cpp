// `ratvision tune`: a search over descriptor options against ground truth,
// every finished trial appended to trials.jsonl, resumable, in shards.
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <numeric>
#include <optional>
#include <set>
#include <thread>

#include "apps/commands.h"
#include "apps/console.h"
#include "apps/data_options.h"
#include "apps/progress.h"
#include "common/error.h"
#include "common/file_io.h"
#include "common/output_folder.h"
#include "eval/plots.h"
#include "eval/tune.h"

namespace ratvision::apps {
namespace fs = std::filesystem;

void addTuneCommand(CLI::App& app, TuneArgs& a) {
  CLI::App* c = app.add_subcommand(
      "tune", "Search descriptor options against ground truth: trials.jsonl (resumable), ranking, best.json");
  addDataOptions(c, a.data, true);
  c->add_option("--space", a.space, "Search space JSON {option: [values] | {min, max, step} | {min, max, log, count}} (required)");
  c->add_option("--out", a.out, "Tune folder (made, or resumed when it is one of ours) (required)");
  c->add_option("--preset", a.preset, "Built-in preset to start from (see `ratvision presets`)");
  c->add_option("--config", a.config, "Descriptor config JSON file to start from (default: intensity_profile)");
  c->add_option("--metric", a.metric, "Ranking metric: auc, r_at_100p, recall_at_1, max_f1 (retrieval); f1, precision, recall (learning)")
      ->capture_default_str();
  c->add_option("--mode", a.mode, "retrieval or learning (default: the metric's)")
      ->check(CLI::IsMember({"retrieval", "learning"}));
  c->add_option("--strategy", a.strategy, "grid (every point) or random (--trials points of the grid)")
      ->capture_default_str()
      ->check(CLI::IsMember({"grid", "random"}));
  c->add_option("--trials", a.trials, "Random: trials drawn from the grid")->check(integerIn(1, 10'000'000));
  c->add_option("--seed", a.seed, "Random: seed of the draw")->capture_default_str()->check(unsignedInteger64());
  c->add_option("--shard", a.shard, "i/N: run only the i-th of N disjoint slices of the trials (1-based)");
  c->add_option("--jobs", a.jobs, "Trial tasks run in parallel (0 = one per core)")
      ->capture_default_str()
      ->check(integerIn(0, 256));
  c->add_option("--store", a.store, "Template store path: fast (8-bit, SIMD) or exact (double)")
      ->capture_default_str()
      ->check(CLI::IsMember({"fast", "exact"}));
  c->add_flag("--quiet", a.quiet, "No progress output");
  addDataOptions(c, a.held_out, true);
  c->add_option("--eval-top", a.eval_top, "Held-out: the top trials scored on the --eval-on-* data")
      ->capture_default_str()
      ->check(integerIn(1, 10'000));
  CLI::App* m = c->add_subcommand("merge", "Merge the trials.jsonl of shards of one sweep into one folder and rank them");
  m->add_option("folders", a.merge_folders, "Tune folders (shards of one sweep)")->required();
  m->add_option("--out", a.out, "New tune folder")->required();
  m->add_flag("--quiet", a.quiet, "No progress output");
}

namespace {

// A metric of a trial line, null when it has none (never operator[] on a
// const Json: an absent key there is undefined behaviour).
const Json& metricOf(const Json& trial, const std::string& metric) {
  static const Json kNull;
  const Json& m = trial.at("metrics");
  const auto it = m.find(metric);
  return it == m.end() ? kNull : *it;
}

size_t trialOf(const Json& trial) { return trial.at("trial").get<size_t>(); }

// The ranking: trials by the metric, best first (ties: lower trial index),
// a trial whose metric is null last.
std::vector<Json> ranked(std::vector<Json> trials, const std::string& metric) {
  auto value = [&](const Json& t) {
    const Json& v = metricOf(t, metric);
    return v.is_number() ? v.get<double>() : -std::numeric_limits<double>::infinity();
  };
  std::stable_sort(trials.begin(), trials.end(), [&](const Json& a, const Json& b) {
    const double x = value(a), y = value(b);
    if (x != y) return x > y;
    return trialOf(a) < trialOf(b);
  });
  return trials;
}

// While a run writes a tune folder it holds an exclusive flock on
// DIR/.ratvision-lock, which names it (pid and command line). The lock goes
// with the process, so a killed run never leaves the folder locked; the
// file stays (removing it would race with the next run's open).
constexpr const char* kTuneLock = ".ratvision-lock";

// The run named in a lock file, as one line.
std::string holderOf(int fd) {
  std::string holder(256, '\0');
  const ssize_t n = ::pread(fd, holder.data(), holder.size(), 0);
  holder.resize(n > 0 ? static_cast<size_t>(n) : 0);
  while (!holder.empty() && holder.back() == '\n') holder.pop_back();
  return holder.empty() ? std::string("it has not written its name yet") : abbreviate(holder, 160);
}

// The run writing tune folder `dir` now, or "" when none is (the lock file
// is only opened, never made: `dir` is an input here).
std::string writerOf(const fs::path& dir) {
  const int fd = ::open((dir / kTuneLock).c_str(), O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return "";
  struct stat st {};
  std::string writer;
  if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && ::flock(fd, LOCK_SH | LOCK_NB) != 0 && errno == EWOULDBLOCK)
    writer = holderOf(fd);
  ::close(fd);
  return writer;
}

class TuneLock {
 public:
  // Takes the lock of `dir` (the file made when absent) and records this
  // run in it (unless only `probing`); an output error naming `shown` and
  // the holder when another run has it.
  TuneLock(const fs::path& dir, const std::string& shown, const std::string& command_line, bool probing = false) {
    const fs::path path = dir / kTuneLock;
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC, 0644);
    if (fd_ < 0) throwOutput(path.string() + ": cannot open the lock file: " + std::strerror(errno));
    struct stat st {};
    if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) fail(path.string() + ": the lock file is not a regular file");
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      if (errno != EWOULDBLOCK) fail(path.string() + ": cannot lock: " + std::strerror(errno));
      fail(shown + ": another `ratvision tune` is writing this tune folder (" + holderOf(fd_) +
           "); wait for it to end or give another --out");
    }
    if (probing) return;
    const std::string me = "pid " + std::to_string(::getpid()) + ": " + command_line + "\n";
    if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, me.data(), me.size(), 0) != static_cast<ssize_t>(me.size()))
      fail(path.string() + ": cannot write the lock file: " + std::strerror(errno));
  }
  ~TuneLock() { ::close(fd_); }
  TuneLock(const TuneLock&) = delete;
  TuneLock& operator=(const TuneLock&) = delete;

 private:
  [[noreturn]] void fail(const std::string& message) {
    ::close(fd_);
    fd_ = -1;
    throwOutput(message);
  }
  int fd_ = -1;
};

std::string cellText(const Json& v) {
  if (v.is_null()) return "";
  if (v.is_number_float()) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.4f", v.get<double>());
    return buf;
  }
  return v.is_string() ? v.get<std::string>() : v.dump();
}

// ranking.csv, ranking.md, best.json and tune.png of a log's trials in `dir`, with
// the column held_out_METRIC after the metric when `held_out` (trial index ->
// metrics on the held-out data) is not empty; returns the Markdown table.
std::string writeRanking(const fs::path& dir, const eval::TrialLog& all, const std::map<size_t, Json>& held_out) {
  // readTrialLog checked every field read here: the sweep's, and each trial's params against the space.
  const std::string metric = all.sweep.at("metric").get<std::string>();
  const std::string mode = all.sweep.at("mode").get<std::string>();
  const std::vector<Json> ranking = ranked(all.trials, metric);
  const std::vector<eval::SearchDimension>& dims = all.dims;
  const std::vector<std::string> metric_cols = mode == "retrieval"
                                                   ? std::vector<std::string>{"auc", "r_at_100p", "recall_at_1", "max_f1", "f1", "precision", "recall"}
                                                   : std::vector<std::string>{"f1", "precision", "recall", "tp", "fp", "fn"};
  const std::string held_col = "held_out_" + metric;
  std::string csv = "rank,trial", md = "| rank | trial |", rule = "|---|---|";
  for (const auto& d : dims) csv += "," + d.key, md += " " + d.key + " |", rule += "---|";
  for (const auto& m : metric_cols) {
    csv += "," + m, md += " " + m + " |", rule += "---|";
    if (m == metric && !held_out.empty()) csv += "," + held_col, md += " " + held_col + " |", rule += "---|";
  }
  csv += "\n";
  md += "\n" + rule + "\n";
  for (size_t r = 0; r < ranking.size(); ++r) {
    const Json& t = ranking[r];
    std::string c = std::to_string(r + 1) + "," + std::to_string(trialOf(t));
    std::string m = "| " + std::to_string(r + 1) + " | " + std::to_string(trialOf(t)) + " |";
    for (const auto& d : dims) {
      const std::string text = cellText(t.at("params").at(d.key));
      c += "," + text, m += " " + text + " |";
    }
    for (const auto& k : metric_cols) {
      c += "," + cellText(metricOf(t, k)), m += " " + cellText(metricOf(t, k)) + " |";
      if (k != metric || held_out.empty()) continue;
      const auto h = held_out.find(trialOf(t));
      const std::string text = h == held_out.end() ? "" : cellText(h->second.at(metric));
      c += "," + text, m += " " + (text.empty() ? std::string("–") : text) + " |";
    }
    csv += c + "\n";
    md += m + "\n";
  }
  writeFileAtomic(dir / "ranking.csv", csv);
  writeFileAtomic(dir / "ranking.md", md);
  if (!ranking.empty()) {
    Json options = all.sweep.at("base_options");
    for (const auto& [k, v] : ranking[0].at("params").items()) options[k] = v;
    const Json best = {{"descriptor", all.sweep.at("descriptor")},
                       {"options", options},
                       {"source", "ratvision tune: trial " + std::to_string(trialOf(ranking[0])) +
                                      " of " + dir.string() + ", best " + metric}};
    writeFileAtomic(dir / "best.json", best.dump(2) + "\n");
    eval::writePng(eval::renderTunePlot(dims, all.trials, metric), dir / "tune.png");
  }
  return md;
}

// Prints the head of the ranking (the header and the top ten).
void printTop(const std::string& md) {
  std::string head;
  size_t lines = 0;
  for (size_t p = 0; p < md.size() && lines < 12; ++p) {
    head += md[p];
    lines += md[p] == '\n';
  }
  std::fputs(head.c_str(), stdout);
}

int runTuneMerge(const TuneArgs& a) {
  eval::TrialLog merged;
  std::map<size_t, Json> by_index;
  std::map<fs::path, std::string> real_paths;   // a folder given twice is found by its real path
  std::map<std::string, std::string> shards;    // "i/N" -> the folder holding it
  size_t shard_count = 0;
  bool unknown_shard = false;                   // a log written before shards were recorded
  for (const std::string& f : a.merge_folders) {
    std::error_code ec;
    if (!fs::exists(f, ec)) throwInput(f + ": no such folder");
    const fs::path real = fs::canonical(f, ec);
    if (const auto [it, added] = real_paths.emplace(ec ? fs::path(f) : real, f); !added)
      throwInput(f + ": given twice (the same folder as " + it->second + ")");
    const fs::path log_path = fs::path(f) / "trials.jsonl";
    if (runFolderCommand(f) != "tune" || !fs::exists(log_path)) throwInput(f + ": not a tune folder (no trials.jsonl)");
    // A shard still being written would be merged in part.
    if (const std::string writer = writerOf(f); !writer.empty())
      throwInput(f + ": a `ratvision tune` run is still writing it (" + writer + "); merge once every shard has finished");
    const eval::TrialLog log = eval::readTrialLog(log_path);
    if (merged.sweep.is_null()) {
      merged.sweep = log.sweep;
      merged.dims = log.dims;
    } else if (log.sweep != merged.sweep) {
      throwInput(f + ": a shard of another sweep than " + a.merge_folders[0] + " (base configuration, dataset, space, metric or strategy differ)");
    }
    if (log.shard.empty()) {
      unknown_shard = true;
    } else {
      const eval::Shard s = eval::parseShard(log.shard);  // checked by readTrialLog
      if (shard_count != 0 && s.count != shard_count)
        throwInput(f + ": shard " + log.shard + ", but " + shards.begin()->second + " is a shard of " +
                   std::to_string(shard_count) + "; merge the shards of one split");
      shard_count = s.count;
      if (const auto [it, added] = shards.emplace(log.shard, f); !added)
        throwInput(f + ": shard " + log.shard + " again (" + it->second + " holds it too)");
    }
    for (const Json& t : log.trials) {
      const size_t i = t.at("trial").get<size_t>();
      const auto [it, added] = by_index.emplace(i, t);
      if (!added && it->second.at("metrics") != t.at("metrics"))
        throwInput(f + ": trial " + std::to_string(i) + " has other metrics than in an earlier folder");
    }
  }
  // Every shard of the split, or the ranking would silently be of a part.
  if (!unknown_shard && shards.size() < shard_count) {
    std::string missing;
    for (size_t i = 1; i <= shard_count; ++i) {
      const std::string s = eval::shardText({i, shard_count});
      if (!shards.count(s)) missing += (missing.empty() ? "" : ", ") + s;
    }
    throwInput("tune merge: shard " + abbreviate(missing, 120) + " missing (" + std::to_string(shards.size()) + " of " +
               std::to_string(shard_count) + " given); merge every shard of the sweep");
  }
  Json first = {{"sweep", merged.sweep}};
  if (!unknown_shard) first["shard"] = "1/1";  // the whole sweep now
  std::string text = first.dump() + "\n";
  for (const auto& [i, t] : by_index) {
    merged.trials.push_back(t);
    text += t.dump() + "\n";
  }
  OutputFolder out(a.out, false, "tune", std::vector<fs::path>(a.merge_folders.begin(), a.merge_folders.end()));
  writeFileAtomic(out.path() / "trials.jsonl", text);
  const std::string md = writeRanking(out.path(), merged, {});
  out.commit();
  printTop(md);
  if (!a.quiet) std::fprintf(userErr(), "wrote %s (%zu trials of %zu folders)\n", out.target().c_str(), by_index.size(), a.merge_folders.size());
  return 0;
}

}  // namespace

int runTune(const TuneArgs& a, const std::string& command_line) {
  if (!a.merge_folders.empty()) return runTuneMerge(a);
  if (a.space.empty()) throwConfig("tune needs --space FILE");
  if (a.out.empty()) throwConfig("tune needs --out DIR");
  const datasets::SynthOptions so = checkDataArgs(a.data);
  // The base configuration and the space: config errors first.
  if (!a.preset.empty() && !a.config.empty()) throwConfig("give --preset or --config, not both");
  std::vector<eval::DescriptorSpec> base_specs =
      namedSpecs(a.preset.empty() ? std::vector<std::string>{} : std::vector<std::string>{a.preset}, a.config);
  eval::DescriptorSpec base;
  if (base_specs.empty()) {
    base.label = base.descriptor = "intensity_profile";
  } else {
    base = base_specs[0];
  }
  const Json resolved = descriptors::Descriptor::create(base.descriptor, base.options, base.where)->options();
  const std::vector<eval::SearchDimension> dims = eval::parseSearchSpace(readJsonFile(a.space), resolved, a.space);
  const auto& names = eval::tuneMetricNames();
  if (std::find(names.begin(), names.end(), a.metric) == names.end()) {
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    throwConfig("--metric '" + abbreviate(a.metric) + "': valid metrics: " + list);
  }
  const bool learning_metric = eval::isLearningMetric(a.metric);
  const std::string mode = a.mode.empty() ? (learning_metric ? "learning" : "retrieval") : a.mode;
  if (mode == "learning" && !learning_metric)
    throwConfig("--metric " + a.metric + " is a retrieval metric; --mode learning ranks by f1, precision or recall");
  if (mode == "retrieval" && learning_metric)
    throwConfig("--metric " + a.metric + " is a learning metric; use --mode learning");
  if (a.strategy == "random" && a.trials == 0) throwConfig("--strategy random needs --trials N");
  if (a.strategy == "grid" && a.trials != 0) throwConfig("--trials goes with --strategy random; a grid runs every point");
  const eval::Shard shard = a.shard.empty() ? eval::Shard{} : eval::parseShard(a.shard);
  // Grid indices only (8 bytes a trial); params and specs are made per batch.
  std::vector<size_t> indices;
  if (a.strategy == "grid") {
    indices.resize(eval::gridSize(dims));
    std::iota(indices.begin(), indices.end(), size_t{0});
  } else {
    indices = eval::randomIndices(dims, a.trials, a.seed);
  }
  indices = eval::shardOf(indices, shard);
  auto trialSpec = [&](size_t index, const Json& params) {
    eval::DescriptorSpec s = base;
    s.label = "trial-" + std::to_string(index);
    for (const auto& [k, v] : params.items()) s.options[k] = v;
    s.where = a.space + ": trial " + std::to_string(index) + " " + params.dump();
    descriptors::Descriptor::create(s.descriptor, s.options, s.where);  // a value out of range is a config error now
    return s;
  };
  for (const size_t i : indices) trialSpec(i, eval::gridTrial(dims, i).params);
  // Held-out data: a source of its own, or the tuning data's with --eval-on-frames.
  const bool held_source = givesSource(a.held_out);
  DataArgs held = a.held_out;
  if (!held_source) {
    if (!a.held_out.gt.empty() || !a.held_out.gt_positions.empty())
      throwConfig("--eval-on-gt needs held-out data: --eval-on-ref/--eval-on-query, --eval-on-images, --eval-on-video or --eval-on-synth-config");
    held = a.data;
    held.prefix = a.held_out.prefix;
    held.frames = a.held_out.frames;
  }
  const bool with_held_out = held_source || !a.held_out.frames.empty();
  const datasets::SynthOptions held_so = with_held_out ? checkDataArgs(held) : datasets::SynthOptions{};

  LoadedData data = loadData(a.data, so, a.quiet, "tune");
  std::optional<LoadedData> held_data;
  if (with_held_out) held_data = loadData(held, held_so, a.quiet, "tune");
  if (held_data && held_data->dataset == data.dataset)
    throwConfig("--eval-on-*: the held-out data is the tuning data; give other frames (--frames A:B --eval-on-frames C:D) or another dataset");
  Json space_json = Json::object();
  for (const auto& d : dims) space_json[d.key] = d.values;
  // What the trials belong to: a log of another sweep is refused.
  const Json sweep = {{"descriptor", base.descriptor}, {"base_options", resolved}, {"space", space_json},
                      {"dataset", data.dataset},       {"metric", a.metric},      {"mode", mode},
                      {"strategy", a.strategy},        {"seed", a.strategy == "random" ? Json(a.seed) : Json(nullptr)},
                      {"trials", a.strategy == "random" ? Json(a.trials) : Json(nullptr)},
                      {"min_gap", a.data.min_gap},     {"store", a.store}};

  // The folder: made with its log, or resumed when it is a tune folder.
  const fs::path dir = a.out;
  std::vector<fs::path> inputs = inputPaths(a.data);
  for (const fs::path& p : inputPaths(a.held_out)) inputs.push_back(p);
  for (const std::string* p : {&a.space, &a.config})
    if (!p->empty()) inputs.emplace_back(*p);
  refuseInputOverlap(dir, inputs);
  const fs::path log_path = dir / "trials.jsonl";
  const std::string shard_text = eval::shardText(shard);
  // Held from before the log is read until the ranking is written: of two
  // runs on one folder, the second exits naming the first.
  std::optional<TuneLock> lock;
  std::error_code ec;
  if (fs::exists(dir, ec)) {
    if (runFolderCommand(dir) != "tune" || !fs::exists(log_path))
      throwOutput(dir.string() + ": not a tune folder (no trials.jsonl); give a new --out");
    lock.emplace(dir, dir.string(), command_line);
  } else {
    // A new folder appears locked: the lock is taken in the temporary folder
    // before the commit. Of two runs that both found it absent, the second
    // to commit fails (OutputFolder refuses a target that changed).
    try {
      OutputFolder made(dir, false, "tune", inputs);
      writeFileAtomic(made.path() / "trials.jsonl", Json{{"shard", shard_text}, {"sweep", sweep}}.dump() + "\n");
      lock.emplace(made.path(), dir.string(), command_line);
      made.commit();
    } catch (const Error& e) {
      lock.reset();
      if (e.kind() == ErrorKind::kOutput && runFolderCommand(dir) == "tune") TuneLock holder(dir, dir.string(), command_line, true);
      throw;  // not held (the other run ended): the original error
    }
  }
  eval::TrialLog log = eval::readTrialLog(log_path);
  if (log.sweep != sweep) {
    throwInput(log_path.string() + ": the trials of another sweep (base configuration, dataset, space, metric or "
               "strategy differ); give a new --out");
  }
  if (!log.shard.empty() && log.shard != shard_text) {
    throwInput(log_path.string() + ": holds shard " + log.shard + " of the sweep, not " + shard_text +
               "; give each shard its own --out");
  }
  if (log.dropped_partial) {
    fs::resize_file(log_path, log.valid_bytes);
    if (!a.quiet) std::fprintf(userErr(), "%s: dropped a last line cut short (an interrupted trial); it runs again\n", log_path.c_str());
  }
  std::set<size_t> finished;
  for (const Json& t : log.trials) finished.insert(trialOf(t));
  log.trials.clear();  // read again once the trials are run
  std::vector<size_t> todo;
  for (const size_t i : indices)
    if (!finished.count(i)) todo.push_back(i);
  if (!a.quiet) {
    std::fprintf(userErr(), "ratvision tune: %zu trials in this shard, %zu finished before, %zu to run\n", indices.size(),
                 indices.size() - todo.size(), todo.size());
  }

  eval::BenchmarkOptions options;
  options.store_path = matching::parseStorePath(a.store);
  options.threads = a.jobs > 0 ? a.jobs : std::max(1u, std::thread::hardware_concurrency());
  options.retrieval = mode == "retrieval";
  options.max_matrix_frames = 0;  // no distance matrices: nothing draws them
  options.skip_bad_frames = a.data.skip_bad_frames;
  if (!todo.empty()) {
    const eval::Posing posing = posingOf(data, a.data.min_gap);
    std::ofstream out(log_path, std::ios::binary | std::ios::app);
    if (!out) throwOutput(log_path.string() + ": cannot append");
    const auto t0 = std::chrono::steady_clock::now();
    // In batches of 64 (4 a thread when more), so that the specs and
    // results (a few MB a trial: match lists per query) of a large sweep are
    // never all in memory: a million-trial grid runs in about 400 MB on the
    // 888-frame synthetic world (1024 a batch: 2.5 GB). Each batch decodes
    // the frames once and describes them once for trials that differ only
    // in matching keys, so a sweep of more than one batch decodes again per
    // batch: small beside the trials' own work.
    const size_t batch = std::max<size_t>(64, 4 * options.threads);
    Progress progress(a.quiet);
    for (size_t start = 0; start < todo.size(); start += batch) {
      std::vector<eval::Trial> trials;
      std::vector<eval::DescriptorSpec> specs;
      for (size_t k = start; k < std::min(todo.size(), start + batch); ++k) {
        trials.push_back(eval::gridTrial(dims, todo[k]));
        specs.push_back(trialSpec(trials.back().index, trials.back().params));
      }
      options.run_done = [&](size_t i, const eval::DescriptorResult& r) {
        const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        out << eval::trialLine(trials[i], eval::trialMetrics(r, options.retrieval), seconds) << '\n';
        out.flush();
        if (!out) throwOutput(log_path.string() + ": cannot append");
      };
      eval::runBenchmark(specs, posing, options, [&](const std::string& s, size_t d, size_t n) { progress.update(s, d, n); });
    }
    progress.finish();
    options.run_done = nullptr;
  }

  // The top trials on the held-out data, written anew each run (held_out.json).
  const eval::TrialLog done = eval::readTrialLog(log_path);
  std::map<size_t, Json> held_out;
  const fs::path held_path = dir / "held_out.json";
  if (held_data) {
    std::vector<Json> top = ranked(done.trials, a.metric);
    top.resize(std::min(top.size(), a.eval_top));
    std::vector<eval::DescriptorSpec> top_specs;
    for (const Json& t : top) top_specs.push_back(trialSpec(trialOf(t), t.at("params")));
    options.skip_bad_frames = held.skip_bad_frames;
    Progress progress(a.quiet);
    const eval::BenchmarkResult r = eval::runBenchmark(top_specs, posingOf(*held_data, held.min_gap), options,
                                                       [&](const std::string& s, size_t d, size_t n) { progress.update("held-out " + s, d, n); });
    progress.finish();
    Json trials_json = Json::array();
    for (size_t i = 0; i < top.size(); ++i) {
      const Json metrics = eval::trialMetrics(r.runs.at(i), options.retrieval);
      held_out[trialOf(top[i])] = metrics;
      trials_json.push_back({{"trial", trialOf(top[i])}, {"params", top[i].at("params")}, {"metrics", metrics}});
    }
    writeFileAtomic(held_path, Json{{"dataset", held_data->dataset}, {"trials", trials_json}}.dump(2) + "\n");
  } else {
    std::error_code unused;
    fs::remove(held_path, unused);  // ours, and stale once the ranking is made without it
  }
  const std::string md = writeRanking(dir, done, held_out);
  printTop(md);
  if (!a.quiet) std::fprintf(userErr(), "wrote %s (%s)\n", dir.c_str(), command_line.c_str());
  return 0;
}

}  // namespace ratvision::apps
