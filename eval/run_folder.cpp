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

Json retrievalJson(const RetrievalMetrics& m) {
  return {{"auc", jsonNumber(m.auc)},
          {"r_at_100p", jsonNumber(m.r_at_100p)},
          {"recall_at_1", jsonNumber(m.recall_at_1)},
          {"recall_at_5", jsonNumber(m.recall_at_5)},
          {"recall_at_10", jsonNumber(m.recall_at_10)},
          {"max_f1", jsonNumber(m.max_f1)},
          {"threshold", jsonNumber(m.threshold)},
          {"precision_at_threshold", jsonNumber(m.precision_at_threshold)},
          {"recall_at_threshold", jsonNumber(m.recall_at_threshold)},
          {"queries", m.queries},
          {"queries_with_gt", m.queries_with_gt}};
}

Json learningJson(const LearningMetrics& m) {
  return {{"expected", m.expected}, {"tp", m.tp},
          {"fp", m.fp},             {"fn", m.fn},
          {"precision", jsonNumber(m.precision)}, {"recall", jsonNumber(m.recall)},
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
  std::snprintf(line, sizeof line, "%-28s %6s %7s %6s %6s %6s %6s %6s %9s %9s\n", "descriptor", "AUC",
                "R@100P", "R@1", "R@5", "TP", "FP", "FN", "templates", "ms/frame");
  out += line;
  for (const auto& r : result.runs) {
    if (!r.skipped.empty()) {
      std::snprintf(line, sizeof line, "%-28s skipped: %s\n", r.spec.label.c_str(), r.skipped.c_str());
    } else {
      std::snprintf(line, sizeof line, "%-28s %6.3f %7.3f %6.3f %6.3f %6zu %6zu %6zu %9zu %9.3f\n",
                    r.spec.label.c_str(), r.retrieval.auc, r.retrieval.r_at_100p,
                    r.retrieval.recall_at_1, r.retrieval.recall_at_5, r.learning.tp, r.learning.fp,
                    r.learning.fn, r.learning.templates, msPerFrame(r));
    }
    out += line;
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
                {"options", r.resolved_options}};
    if (!r.skipped.empty()) {
      run["skipped"] = r.skipped;
      run["folder"] = nullptr;
    } else {
      run["folder"] = names[i];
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
  bool top_done = false;
  for (size_t i = 0; i < result.runs.size(); ++i) {
    const auto& r = result.runs[i];
    if (!r.skipped.empty()) continue;
    const fs::path sub = dir / names[i];
    makeFolder(sub);
    writeMatchesCsv(r.matches, sub / "matches.csv");
    writePrCsv(r.retrieval.curve, sub / "pr.csv");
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
  }
  writePng(renderPrCurves(curves), dir / "pr.png");
  writeFileAtomic(dir / "results.json", resultsJson(result, context).dump(2) + "\n");
}

}  // namespace ratvision::eval
