// The `slam` command's table, results.json and run folder.
#include <cstdio>
#include <set>

#include "common/error.h"
#include "common/file_io.h"
#include "eval/plots.h"
#include "eval/result_files.h"
#include "eval/run_folder.h"
#include "eval/trajectory.h"

#include <opencv2/imgproc.hpp>

namespace ratvision::eval {
namespace fs = std::filesystem;
namespace {

std::vector<std::string> slamFolderNames(const std::vector<SlamRun>& runs) {
  std::set<std::string> used;
  std::vector<std::string> names;
  for (const auto& r : runs) names.push_back(uniqueFolderName(r.label + "-" + r.backend, used));
  return names;
}

Json loopClosureJson(const LearningMetrics& m) {
  return {{"loop_closures", m.tp + m.fp + m.soft_claims},
          {"lc_tp", m.tp},
          {"lc_fp", m.fp},
          {"lc_soft", m.soft_claims},
          {"lc_precision", jsonNumber(m.precision)},
          {"lc_recall", jsonNumber(m.recall)},
          {"chance_precision", jsonNumber(m.chance_precision)},
          {"chance_recall", jsonNumber(m.chance_recall)},
          {"expected", m.expected}};
}

Json optionalNumber(const std::optional<double>& v) { return v ? jsonNumber(*v) : Json(nullptr); }

std::string cell(const std::optional<double>& v, const char* format) {
  if (!v) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, format, *v);
  return buf;
}

// poses.csv: frame,template,experience,x,y,theta (the back end's estimate in its own space).
void writePosesCsv(const std::vector<FrameRecord>& frames, const fs::path& path) {
  std::string out = "frame,template,experience,x,y,theta\n";
  for (const auto& f : frames) {
    out += std::to_string(f.frame) + ',' +
           (f.template_id == matching::kBlankTemplate ? std::string("blank") : std::to_string(f.template_id)) + ',' +
           (f.map.experience < 0 ? std::string("none") : std::to_string(f.map.experience)) + ',' +
           formatNumber(f.backend_pose.x) + ',' + formatNumber(f.backend_pose.y) + ',' +
           formatNumber(f.backend_pose.theta) + '\n';
  }
  writeFileAtomic(path, out);
}

// loop_closures.csv's correct: 1 or 0; empty when the run has no ground
// truth or the pair is soft only (neither true nor false).
const char* claimCell(ClaimVerdict v, bool scored) {
  if (!scored) return "";
  switch (v) {
    case ClaimVerdict::kTrue: return "1";
    case ClaimVerdict::kFalse: return "0";
    case ClaimVerdict::kSoft:
    case ClaimVerdict::kReference: return "";
  }
  return "";
}

// loop_closures.csv: frame,experience,experience_frame,correct,distance_m,
// one row per loop closure of the map; correct as claimCell, distance_m
// empty when the run has no positions.
void writeLoopClosuresCsv(const MapMetrics& map, const fs::path& path) {
  std::string out = "frame,experience,experience_frame,correct,distance_m\n";
  for (const MapClaim& c : map.claims) {
    out += std::to_string(c.claim.frame) + ',' + std::to_string(c.claim.template_id) + ',' +
           std::to_string(c.claim.template_frame) + ',' + claimCell(c.claim.verdict, map.scored) + ',' +
           (c.distance_m ? formatNumber(*c.distance_m) : std::string()) + '\n';
  }
  writeFileAtomic(path, out);
}

cv::Mat beliefImage(const cv::Mat1b& belief) {
  if (belief.empty()) return cv::Mat3b(1, 1, cv::Vec3b(0, 0, 0));
  const int scale = std::max(1, 400 / std::max(belief.cols, belief.rows));
  cv::Mat big;
  cv::resize(belief, big, cv::Size(belief.cols * scale, belief.rows * scale), 0, 0, cv::INTER_NEAREST);
  return big;
}

}  // namespace

std::string formatSlamTable(const std::vector<SlamRun>& runs) {
  std::string out;
  char line[512];
  std::snprintf(line, sizeof line, "%-24s %-9s %7s %7s %7s %7s %11s %8s %9s\n", "descriptor", "backend", "fe P",
                "fe R", "map P", "map R", "experiences", "ATE m", "ms/frame");
  out += line;
  for (const auto& r : runs) {
    const std::string fe_p = r.front_end ? cell(r.front_end->precision, "%.3f") : "-";
    const std::string fe_r = r.front_end ? cell(r.front_end->recall, "%.3f") : "-";
    // A replay without ground truth has no map precision or recall: missing, not 0.
    const std::string map_p = r.map.scored ? cell(r.map.lc.precision, "%.3f") : "-";
    const std::string map_r = r.map.scored ? cell(r.map.lc.recall, "%.3f") : "-";
    std::snprintf(line, sizeof line, "%-24s %-9s %7s %7s %7s %7s %11zu %8s %9.3f\n", r.label.c_str(),
                  r.backend.c_str(), fe_p.c_str(), fe_r.c_str(), map_p.c_str(), map_r.c_str(),
                  r.map.experiences, cell(r.map.ate_rmse_m, "%.3f").c_str(),
                  r.backend_ms_per_frame + r.map_ms_per_frame);
    out += line;
  }
  return out;
}

Json slamResultsJson(const std::vector<SlamRun>& runs, const Json& context) {
  Json j = context;
  Json arr = Json::array();
  const auto names = slamFolderNames(runs);
  for (size_t i = 0; i < runs.size(); ++i) {
    const SlamRun& r = runs[i];
    Json map = loopClosureJson(r.map.lc);
    map["loop_closures"] = r.map.loop_closures;
    if (!r.map.scored) {
      for (const char* k : {"lc_tp", "lc_fp", "lc_soft", "lc_precision", "lc_recall", "chance_precision", "chance_recall",
                            "expected"})
        map[k] = nullptr;
    }
    map["loop_closure_links"] = r.map.loop_closure_links;
    map["experiences"] = r.map.experiences;
    map["links"] = r.map.links;
    map["ate_rmse_m"] = optionalNumber(r.map.ate_rmse_m);
    map["ate_max_m"] = optionalNumber(r.map.ate_max_m);
    Json run = {{"descriptor", r.label},
                {"preset", r.preset.empty() ? Json(nullptr) : Json(r.preset)},
                {"backend", r.backend},
                {"backend_options", r.backend_options},
                {"folder", names[i]},
                {"map", map},
                {"timings", {{"backend_ms_per_frame", r.backend_ms_per_frame},
                             {"map_ms_per_frame", r.map_ms_per_frame}}}};
    if (r.front_end) {
      const LearningMetrics& f = *r.front_end;
      run["front_end"] = loopClosureJson(f);
      run["front_end"]["templates"] = f.templates;
    } else {
      run["front_end"] = nullptr;
    }
    arr.push_back(run);
  }
  j["runs"] = arr;
  return j;
}

void writeSlamRunFolder(const std::vector<SlamRun>& runs, const Json& context, const std::vector<Pose2>* truth,
                        const fs::path& dir) {
  const auto names = slamFolderNames(runs);
  for (size_t i = 0; i < runs.size(); ++i) {
    const SlamRun& r = runs[i];
    const fs::path sub = dir / names[i];
    makeFolder(sub);
    writeExperiencesCsv(r.experiences, sub / "experiences.csv");
    writeLinksCsv(r.links, sub / "links.csv");
    writePosesCsv(r.frames, sub / "poses.csv");
    writeLoopClosuresCsv(r.map, sub / "loop_closures.csv");
    writeReplayCsv(r.input, sub / "replay.csv");
    std::vector<cv::Point2d> path;
    if (truth && r.experiences.size() >= 2) {
      // The ground truth moved onto the map by the similarity that best maps
      // the true positions of the experiences' frames onto the experiences.
      std::vector<Pose2> at_experiences, map_positions;
      for (const auto& e : r.experiences) {
        at_experiences.push_back((*truth)[e.frame]);
        map_positions.push_back(e.map);
      }
      const Similarity2 s = alignUmeyama(at_experiences, map_positions);
      for (const auto& p : *truth) {
        const Pose2 q = s.apply(p);
        path.push_back({q.x, q.y});
      }
    }
    writePng(renderExperienceMap(r.experiences, r.links, path), sub / "map.png");
    writePng(beliefImage(r.belief), sub / "posecells.png");
  }
  writeFileAtomic(dir / "results.json", slamResultsJson(runs, context).dump(2) + "\n");
}

}  // namespace ratvision::eval
