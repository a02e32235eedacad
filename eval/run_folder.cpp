#include "eval/run_folder.h"

#include <cmath>
#include <cstdio>
#include <set>

#include "common/error.h"
#include "common/fault_injection.h"
#include "common/file_io.h"
#include "eval/plots.h"
#include "eval/result_files.h"

namespace ratvision::eval {
namespace fs = std::filesystem;

// Folder name of a run: its label with anything but [A-Za-z0-9_.-] as '_'.
std::string uniqueFolderName(const std::string& label, std::set<std::string>& used) {
  std::string s;
  for (char c : label) s += (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.') ? c : '_';
  if (s.empty()) s = "run";
  std::string name = s;
  for (int i = 2; used.count(name); ++i) name = s + "_" + std::to_string(i);
  used.insert(name);
  return name;
}

void makeFolder(const fs::path& dir) {
  std::error_code ec;
  if (!fs::create_directory(dir, ec)) throwOutput(dir.string() + ": cannot create folder: " + ec.message());
  fileOperationDone();
}

Json jsonNumber(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

Json badFramesJson(const std::vector<BadFrame>& bad_frames) {
  Json bad = Json::array();
  for (const auto& b : bad_frames) bad.push_back({{"frame", b.frame}, {"error", b.message}});
  return bad;
}

namespace {

Json numbers(const std::vector<double>& values) {
  Json out = Json::array();
  for (double v : values) out.push_back(jsonNumber(v));
  return out;
}

Json chanceJson(const RetrievalChance& c) {
  return {{"auc", jsonNumber(c.auc)},
          {"r_at_100p", jsonNumber(c.r_at_100p)},
          {"max_f1", jsonNumber(c.max_f1)},
          {"extended_precision", jsonNumber(c.extended_precision)},
          {"recall_at_1", jsonNumber(c.recall_at_1)},
          {"recall_at_5", jsonNumber(c.recall_at_5)},
          {"recall_at_10", jsonNumber(c.recall_at_10)},
          {"recall_at_n", numbers(c.recall_at_n)},
          {"precision_at_n", numbers(c.precision_at_n)}};
}

Json retrievalJson(const RetrievalMetrics& m) {
  return {{"auc", jsonNumber(m.auc)},
          {"r_at_100p", jsonNumber(m.r_at_100p)},
          {"recall_at_1", jsonNumber(m.recall_at_1)},
          {"recall_at_5", jsonNumber(m.recall_at_5)},
          {"recall_at_10", jsonNumber(m.recall_at_10)},
          {"recall_at_n", numbers(m.recall_at_n)},
          {"precision_at_n", numbers(m.precision_at_n)},
          {"extended_precision", jsonNumber(m.extended_precision)},
          {"max_f1", jsonNumber(m.max_f1)},
          {"threshold", jsonNumber(m.threshold)},
          {"precision_at_threshold", jsonNumber(m.precision_at_threshold)},
          {"recall_at_threshold", jsonNumber(m.recall_at_threshold)},
          {"queries", m.queries},
          {"queries_with_gt", m.queries_with_gt},
          {"soft_matches", m.soft_matches},
          {"chance", chanceJson(m.chance)}};
}

Json learningJson(const LearningMetrics& m) {
  return {{"expected", m.expected},
          {"tp", m.tp},
          {"fp", m.fp},
          {"fn", m.fn},
          {"soft_claims", m.soft_claims},
          {"reference_claims", m.reference_claims},
          {"precision", jsonNumber(m.precision)},
          {"recall", jsonNumber(m.recall)},
          {"chance_precision", jsonNumber(m.chance_precision)},
          {"chance_recall", jsonNumber(m.chance_recall)},
          {"templates", m.templates}};
}

std::vector<std::string> folderNames(const BenchmarkResult& result) {
  std::set<std::string> used;
  std::vector<std::string> names;
  for (const auto& r : result.runs) names.push_back(uniqueFolderName(r.spec.label, used));
  return names;
}

double msPerFrame(const DescriptorResult& r) {
  return r.timings.describe_ms_per_frame + r.timings.learning_ms_per_frame;
}

}  // namespace

std::string formatTable(const BenchmarkResult& result) {
  std::string out;
  char line[512];
  std::snprintf(line, sizeof line, "%-28s %7s %6s %7s %6s %6s %6s %6s %6s %9s %9s\n", "descriptor", "queries", "AUC",
                "R@100P", "R@1", "R@5", "TP", "FP", "FN", "templates", "ms/frame");
  out += line;
  const DescriptorResult* first = nullptr;  // the first run that ran: its chance row
  bool same_chance = true;
  for (const auto& r : result.runs) {
    if (!r.skipped.empty()) {
      std::snprintf(line, sizeof line, "%-28s skipped: %s\n", r.spec.label.c_str(), r.skipped.c_str());
    } else {
      std::snprintf(line, sizeof line, "%-28s %7zu %6.3f %7.3f %6.3f %6.3f %6zu %6zu %6zu %9zu %9.3f\n",
                    r.spec.label.c_str(), r.retrieval.queries_with_gt, r.retrieval.auc, r.retrieval.r_at_100p,
                    r.retrieval.recall_at_1, r.retrieval.recall_at_5, r.learning.tp, r.learning.fp,
                    r.learning.fn, r.learning.templates, msPerFrame(r));
      if (!first) first = &r;
      same_chance = same_chance && r.retrieval.chance.auc == first->retrieval.chance.auc &&
                    r.retrieval.chance.recall_at_1 == first->retrieval.chance.recall_at_1;
    }
    out += line;
  }
  if (first) {
    const RetrievalChance& c = first->retrieval.chance;
    std::snprintf(line, sizeof line, "%-28s %7s %6.3f %7.3f %6.3f %6.3f\n",
                  same_chance ? "chance (random ranking)" : "chance (first run)", "", c.auc, c.r_at_100p,
                  c.recall_at_1, c.recall_at_5);
    out += line;
  }
  out += gapWarnings(result);
  return out;
}

std::string gapWarnings(const BenchmarkResult& result) {
  std::string out;
  const size_t rows = result.gt_pairs + result.dropped_by_gap;
  if (rows > 0 && 2 * result.dropped_by_gap > rows) {
    out += "warning: --min-gap " + std::to_string(result.min_gap) + " drops " + std::to_string(result.dropped_by_gap) +
           " of " + std::to_string(rows) + " ground-truth rows (pairs closer than the gap are never compared)\n";
  }
  for (const auto& r : result.runs) {
    if (!r.skipped.empty() || r.retrieval.queries_with_gt >= kFewQueries) continue;
    out += "warning: " + r.spec.label + " scores " + std::to_string(r.retrieval.queries_with_gt) +
           " queries (fewer than " + std::to_string(kFewQueries) + "): its numbers say little; " +
           (result.two_traversals ? std::string("give more queries with ground truth")
                                  : "with --min-gap " + std::to_string(result.min_gap) + ", try a smaller gap or more data") +
           "\n";
  }
  return out;
}

Json resultsJson(const BenchmarkResult& result, const Json& context) {
  Json j = context;
  Json runs = Json::array();
  const auto names = folderNames(result);
  for (size_t i = 0; i < result.runs.size(); ++i) {
    const auto& r = result.runs[i];
    Json run = {{"label", r.spec.label},
                {"descriptor", r.spec.descriptor},
                {"preset", r.spec.preset.empty() ? Json(nullptr) : Json(r.spec.preset)},
                {"source", r.spec.source},
                {"options", r.resolved_options},
                {"sequence", r.resolved_sequence}};
    if (!r.skipped.empty()) {
      run["skipped"] = r.skipped;
      run["folder"] = nullptr;
    } else {
      run["folder"] = names[i];
      run["queries"] = r.retrieval.queries_with_gt;
      run["dropped_by_gap"] = result.dropped_by_gap;
      run["retrieval"] = retrievalJson(r.retrieval);
      run["learning"] = learningJson(r.learning);
      run["learning"]["blank_frames"] = r.blank_frames;
      run["timings"] = {{"describe_ms_per_frame", r.timings.describe_ms_per_frame},
                        {"retrieval_ms_per_query", r.timings.retrieval_ms_per_query},
                        {"learning_ms_per_frame", r.timings.learning_ms_per_frame},
                        {"ms_per_frame", msPerFrame(r)}};
    }
    runs.push_back(run);
  }
  j["runs"] = runs;
  j["bad_frames"] = badFramesJson(result.bad_frames);
  j["num_refs"] = result.num_refs;
  j["num_queries"] = result.num_queries;
  j["decode_ms_per_frame"] = result.decode_ms_per_frame;
  return j;
}

void writeRunFolder(const BenchmarkResult& result, const Json& context, const fs::path& dir) {
  const auto names = folderNames(result);
  std::vector<Curve> curves;
  std::vector<RecallCurve> recalls;
  bool top_done = false;
  for (size_t i = 0; i < result.runs.size(); ++i) {
    const auto& r = result.runs[i];
    if (!r.skipped.empty()) continue;
    const fs::path sub = dir / names[i];
    makeFolder(sub);
    writeMatchesCsv(r.matches, sub / "matches.csv");
    writePrCsv(r.retrieval.curve, sub / "pr.csv");
    writeRecallAtNCsv(r.retrieval, sub / "recall_at_n.csv");
    writeTemplatesCsv(r.events, sub / "templates.csv");
    const cv::Mat3b templates = renderTemplates(r.events);
    writePng(templates, sub / "templates.png");
    cv::Mat3b distance;
    if (!r.distances.empty()) {
      distance = renderDistanceMatrix(r.distances);
      writePng(distance, sub / "distance.png");
    }
    if (!top_done) {
      writePng(templates, dir / "templates.png");
      if (!distance.empty()) writePng(distance, dir / "distance.png");
      top_done = true;
    }
    curves.push_back({r.spec.label, r.retrieval.curve, r.retrieval.auc});
    recalls.push_back({r.spec.label, r.retrieval.recall_at_n, r.retrieval.chance.recall_at_n});
  }
  writePng(renderPrCurves(curves), dir / "pr.png");
  writePng(renderRecallAtN(recalls), dir / "recall_at_n.png");
  writeFileAtomic(dir / "results.json", resultsJson(result, context).dump(2) + "\n");
}

}  // namespace ratvision::eval
