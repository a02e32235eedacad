#include "eval/result_files.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <sstream>

#include "common/error.h"
#include "common/file_io.h"

namespace ratvision::eval {
namespace {

using matching::LearningEvent;
using matching::QueryMatches;

// Splits one CSV file into its data lines' fields after checking the header.
class CsvReader {
 public:
  CsvReader(const std::filesystem::path& path, const std::string& header)
      : path_(path), text_(readTextFile(path)) {
    std::string line;
    if (!nextLine(line) || line != header) fail("expected the header '" + header + "'");
  }

  /// The next non-empty line's fields, false at the end.
  bool next(std::vector<std::string>& fields, size_t expected_fields) {
    std::string line;
    do {
      if (!nextLine(line)) return false;
    } while (line.empty());
    fields.clear();
    size_t start = 0;
    for (size_t comma; (comma = line.find(',', start)) != std::string::npos; start = comma + 1) {
      fields.push_back(line.substr(start, comma - start));
    }
    fields.push_back(line.substr(start));
    if (fields.size() != expected_fields) {
      fail(std::to_string(fields.size()) + " fields, expected " + std::to_string(expected_fields));
    }
    return true;
  }

  uint32_t parseIndex(const std::string& s, const char* what) const {
    uint32_t v = 0;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc() || end != s.data() + s.size() || s.empty()) {
      fail(std::string(what) + " '" + s + "' is not a non-negative integer");
    }
    return v;
  }

  double parseNumber(const std::string& s, const char* what) const {
    double v = 0.0;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc() || end != s.data() + s.size() || s.empty()) {
      fail(std::string(what) + " '" + s + "' is not a number");
    }
    return v;
  }

  size_t line() const { return line_no_; }  // of the last line read, 1-based

  [[noreturn]] void fail(const std::string& message) const {
    throwInput(path_.string() + ":" + std::to_string(line_no_) + ": " + message);
  }

 private:
  bool nextLine(std::string& line) {
    if (pos_ >= text_.size()) return false;
    size_t end = text_.find('\n', pos_);
    if (end == std::string::npos) end = text_.size();
    line = text_.substr(pos_, end - pos_);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    pos_ = end + 1;
    ++line_no_;
    return true;
  }

  std::filesystem::path path_;
  std::string text_;
  size_t pos_ = 0;
  size_t line_no_ = 0;
};

}  // namespace

std::string formatNumber(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buf[64];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof(buf), value);
  (void)ec;  // 64 characters always hold a double's shortest form
  return std::string(buf, end);
}

void writeMatchesCsv(const std::vector<QueryMatches>& matches, const std::filesystem::path& path) {
  std::string out = "query,rank,ref,distance\n";
  for (const QueryMatches& qm : matches) {
    for (size_t i = 0; i < qm.best.size(); ++i) {
      out += std::to_string(qm.query) + ',' + std::to_string(i + 1) + ',' +
             std::to_string(qm.best[i].id) + ',' + formatNumber(qm.best[i].error) + '\n';
    }
  }
  writeFileAtomic(path, out);
}

void writePrCsv(const std::vector<PrPoint>& curve, const std::filesystem::path& path) {
  std::string out = "threshold,precision,recall\n";
  for (const PrPoint& p : curve) {
    out += formatNumber(p.threshold) + ',' + formatNumber(p.precision) + ',' +
           formatNumber(p.recall) + '\n';
  }
  writeFileAtomic(path, out);
}

void writeRecallAtNCsv(const RetrievalMetrics& m, const std::filesystem::path& path) {
  const auto cell = [](const std::vector<double>& v, size_t i) {
    return i < v.size() && std::isfinite(v[i]) ? formatNumber(v[i]) : std::string();
  };
  std::string out = "n,recall,precision,chance_recall,chance_precision\n";
  for (size_t i = 0; i < kMaxRankN; ++i) {
    out += std::to_string(i + 1) + ',' + cell(m.recall_at_n, i) + ',' + cell(m.precision_at_n, i) + ',' +
           cell(m.chance.recall_at_n, i) + ',' + cell(m.chance.precision_at_n, i) + '\n';
  }
  writeFileAtomic(path, out);
}

void writeTemplatesCsv(const std::vector<LearningEvent>& events,
                       const std::filesystem::path& path) {
  std::string out = "frame,template,status,error\n";
  for (const LearningEvent& e : events) {
    if (e.blank()) {
      out += std::to_string(e.frame) + ",blank,blank," + formatNumber(e.error) + '\n';
      continue;
    }
    out += std::to_string(e.frame) + ',' + std::to_string(e.template_id) + ',' +
           (e.is_new ? "new" : "matched") + ',' + formatNumber(e.error) + '\n';
  }
  writeFileAtomic(path, out);
}

std::vector<MatchRow> readMatchesCsv(const std::filesystem::path& path) {
  CsvReader csv(path, "query,rank,ref,distance");
  std::vector<MatchRow> rows;
  std::vector<std::string> f;
  while (csv.next(f, 4)) {
    MatchRow row{csv.parseIndex(f[0], "query"), csv.parseIndex(f[1], "rank"),
                 csv.parseIndex(f[2], "ref"), csv.parseNumber(f[3], "distance")};
    if (row.rank == 0) csv.fail("rank 0 (ranks are 1-based)");
    rows.push_back(row);
  }
  return rows;
}

std::vector<PrPoint> readPrCsv(const std::filesystem::path& path) {
  CsvReader csv(path, "threshold,precision,recall");
  std::vector<PrPoint> curve;
  std::vector<std::string> f;
  while (csv.next(f, 3)) {
    curve.push_back({csv.parseNumber(f[0], "threshold"), csv.parseNumber(f[1], "precision"),
                     csv.parseNumber(f[2], "recall")});
  }
  return curve;
}

std::vector<LearningEvent> readTemplatesCsv(const std::filesystem::path& path) {
  CsvReader csv(path, "frame,template,status,error");
  std::vector<LearningEvent> events;
  std::vector<std::string> f;
  while (csv.next(f, 4)) {
    LearningEvent e;
    e.frame = csv.parseIndex(f[0], "frame");
    if (f[2] == "blank") {
      if (f[1] != "blank") csv.fail("template '" + f[1] + "' of a blank frame, expected blank");
      e.template_id = matching::kBlankTemplate;
    } else {
      e.template_id = csv.parseIndex(f[1], "template");
    }
    if (f[2] != "new" && f[2] != "matched" && f[2] != "blank") {
      csv.fail("status '" + f[2] + "', expected new, matched or blank");
    }
    e.is_new = f[2] == "new";
    e.error = csv.parseNumber(f[3], "error");
    events.push_back(e);
  }
  return events;
}

void writeReplayCsv(const std::vector<ReplayRow>& rows, const std::filesystem::path& path) {
  std::string out = "frame,template,vtrans,vrot\n";
  for (const ReplayRow& r : rows) {
    out += std::to_string(r.frame) + ',' +
           (r.template_id == matching::kBlankTemplate ? std::string("blank") : std::to_string(r.template_id)) + ',' +
           formatNumber(r.odo.vtrans) + ',' + formatNumber(r.odo.vrot) + '\n';
  }
  writeFileAtomic(path, out);
}

void writeExperiencesCsv(const std::vector<slam::Experience>& experiences, const std::filesystem::path& path) {
  std::string out = "id,frame,template,x,y,theta\n";
  for (const auto& e : experiences) {
    out += std::to_string(e.id) + ',' + std::to_string(e.frame) + ',' + std::to_string(e.template_id) + ',' +
           formatNumber(e.map.x) + ',' + formatNumber(e.map.y) + ',' + formatNumber(e.map.theta) + '\n';
  }
  writeFileAtomic(path, out);
}

void writeLinksCsv(const std::vector<slam::Link>& links, const std::filesystem::path& path) {
  std::string out = "from,to,frame,d,heading,facing,loop_closure\n";
  for (const auto& l : links) {
    out += std::to_string(l.from) + ',' + std::to_string(l.to) + ',' + std::to_string(l.frame) + ',' +
           formatNumber(l.d) + ',' + formatNumber(l.heading) + ',' + formatNumber(l.facing) + ',' +
           (l.loop_closure ? "1" : "0") + '\n';
  }
  writeFileAtomic(path, out);
}

// Speeds a replay may carry, m/s and rad/s: beyond any vehicle, and small
// enough that no sum over frames overflows.
constexpr double kMaxReplaySpeed = 1e6;

std::vector<ReplayRow> readReplayCsv(const std::filesystem::path& path) {
  CsvReader csv(path, "frame,template,vtrans,vrot");
  std::vector<ReplayRow> rows;
  std::vector<std::string> f;
  int64_t largest = -1;
  while (csv.next(f, 4)) {
    ReplayRow r;
    // Frame f on line f + 2, so that a back end's error at a frame can name its line.
    if (csv.line() != rows.size() + 2) csv.fail("an empty line before this row (a replay has one row per line)");
    r.frame = csv.parseIndex(f[0], "frame");
    if (r.frame != rows.size()) {
      csv.fail("frame " + f[0] + ", expected " + std::to_string(rows.size()) + " (frames are 0, 1, 2, ... in order)");
    }
    if (f[1] != "blank") {
      r.template_id = csv.parseIndex(f[1], "template");
      if (r.template_id == matching::kBlankTemplate || static_cast<int64_t>(r.template_id) > largest + 1) {
        csv.fail("template " + f[1] + " jumps above the next new id " + std::to_string(largest + 1));
      }
      largest = std::max<int64_t>(largest, r.template_id);
    }
    r.odo.vtrans = csv.parseNumber(f[2], "vtrans");
    r.odo.vrot = csv.parseNumber(f[3], "vrot");
    if (!std::isfinite(r.odo.vtrans) || !std::isfinite(r.odo.vrot)) csv.fail("odometry is not finite");
    if (std::abs(r.odo.vtrans) > kMaxReplaySpeed || std::abs(r.odo.vrot) > kMaxReplaySpeed) {
      csv.fail("odometry vtrans " + abbreviate(f[2]) + ", vrot " + abbreviate(f[3]) + " is beyond 1e6 (m/s, rad/s)");
    }
    rows.push_back(r);
  }
  if (rows.empty()) csv.fail("no frames");
  return rows;
}

}  // namespace ratvision::eval
