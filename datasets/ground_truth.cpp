#include "datasets/ground_truth.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "common/error.h"
#include "datasets/csv.h"

namespace ratvision::datasets {
namespace {
constexpr const char* kMatchListLayout = "query,ref[,hard]";


void insertSorted(std::vector<uint32_t>& refs, uint32_t ref) {
  auto it = std::lower_bound(refs.begin(), refs.end(), ref);
  if (it == refs.end() || *it != ref) refs.insert(it, ref);
}

size_t countPairs(const std::vector<std::vector<uint32_t>>& refs) {
  size_t n = 0;
  for (const auto& r : refs) n += r.size();
  return n;
}

// A match list's hard flag (VPR_Tutorial's GThard / GTsoft); every pair is hard without it.
bool hardFlag(const std::filesystem::path& path, const CsvRow& row) {
  return row.fields.size() < 3 || csvFlag(path, row, 2, "hard flag (1: hard pair, 0: soft pair)");
}
}  // namespace

GroundTruth::GroundTruth(size_t num_queries, size_t num_refs)
    : refs_(num_queries), hard_(num_queries), num_refs_(num_refs) {}

void GroundTruth::add(uint32_t query, uint32_t ref, bool hard) {
  insertSorted(refs_.at(query), ref);
  if (hard) insertSorted(hard_.at(query), ref);
}

bool GroundTruth::contains(uint32_t query, uint32_t ref) const {
  if (query >= refs_.size()) return false;
  return std::binary_search(refs_[query].begin(), refs_[query].end(), ref);
}

bool GroundTruth::isHard(uint32_t query, uint32_t ref) const {
  if (query >= hard_.size()) return false;
  return std::binary_search(hard_[query].begin(), hard_[query].end(), ref);
}

bool GroundTruth::hasRefBefore(uint32_t query, uint32_t ref_end) const {
  if (query >= hard_.size()) return false;
  return !hard_[query].empty() && hard_[query].front() < ref_end;
}

size_t GroundTruth::numPairs() const { return countPairs(refs_); }
size_t GroundTruth::numHardPairs() const { return countPairs(hard_); }

GroundTruth GroundTruth::asOneSequence() const {
  size_t n = num_refs_ + refs_.size();
  GroundTruth out(n, n);
  for (size_t q = 0; q < refs_.size(); ++q) {
    const auto query = static_cast<uint32_t>(num_refs_ + q);
    for (uint32_t r : refs_[q]) out.add(query, r, isHard(static_cast<uint32_t>(q), r));
  }
  return out;
}

GroundTruth GroundTruth::restricted(size_t q_begin, size_t q_end, size_t r_begin, size_t r_end) const {
  GroundTruth out(q_end - q_begin, r_end - r_begin);
  for (size_t q = q_begin; q < q_end && q < refs_.size(); ++q) {
    for (uint32_t r : refs_[q]) {
      if (r >= r_begin && r < r_end) {
        out.add(static_cast<uint32_t>(q - q_begin), static_cast<uint32_t>(r - r_begin),
                isHard(static_cast<uint32_t>(q), r));
      }
    }
  }
  return out;
}

GroundTruth loadMatchList(const std::filesystem::path& path, size_t num_queries,
                          size_t num_refs) {
  GroundTruth gt(num_queries, num_refs);
  for (const CsvRow& row : readCsv(path)) {
    csvMaxColumns(path, row, 3, kMatchListLayout);
    size_t q = csvIndex(path, row, 0, num_queries, "query");
    size_t r = csvIndex(path, row, 1, num_refs, "ref");
    gt.add(static_cast<uint32_t>(q), static_cast<uint32_t>(r), hardFlag(path, row));
  }
  if (gt.numPairs() == 0) throwInput(path.string() + ": no ground-truth pairs");
  if (gt.numHardPairs() == 0) throwInput(path.string() + ": every pair is soft (hard=0); recall needs hard pairs");
  return gt;
}

GroundTruth loadRevisitList(const std::filesystem::path& path, size_t num_frames, size_t min_gap,
                            size_t* ignored_within_gap) {
  GroundTruth gt(num_frames, num_frames);
  size_t ignored = 0;
  const std::vector<CsvRow> rows = readCsv(path);
  for (const CsvRow& row : rows) {
    csvMaxColumns(path, row, 3, kMatchListLayout);
    const size_t q = csvIndex(path, row, 0, num_frames, "query");
    const size_t r = csvIndex(path, row, 1, num_frames, "ref");
    const bool hard = hardFlag(path, row);
    const std::string at = path.string() + ":" + std::to_string(row.line) + ": ";
    if (r == q) throwInput(at + "ref equals query (" + std::to_string(q) + "); a frame cannot revisit itself");
    if (r > q) {
      throwInput(at + "ref " + std::to_string(r) + " is after query " + std::to_string(q) +
                 "; in one sequence a query revisits an earlier frame");
    }
    if (q <= min_gap || r >= q - min_gap) {  // never compared: q is compared with r < q - min_gap only
      ++ignored;
      continue;
    }
    gt.add(static_cast<uint32_t>(q), static_cast<uint32_t>(r), hard);
  }
  if (rows.empty()) throwInput(path.string() + ": no ground-truth pairs");
  if (gt.numPairs() == 0) {
    throwInput(path.string() + ": no ground-truth pair is reachable with min gap " + std::to_string(min_gap) +
               " (all " + std::to_string(rows.size()) + " rows have ref + gap >= query)");
  }
  if (gt.numHardPairs() == 0) {
    throwInput(path.string() + ": no hard ground-truth pair is reachable with min gap " + std::to_string(min_gap) +
               " (every reachable row has hard=0); recall needs hard pairs");
  }
  if (ignored_within_gap) *ignored_within_gap = ignored;
  return gt;
}

void requireReachablePairs(const GroundTruth& gt, size_t min_gap, const std::string& what) {
  for (size_t q = 0; q < gt.numQueries(); ++q) {
    const auto& refs = gt.hardRefsOf(static_cast<uint32_t>(q));
    if (!refs.empty() && q > min_gap && refs.front() < q - min_gap) return;
  }
  throwInput(what + ": no ground-truth pair is reachable with min gap " + std::to_string(min_gap) +
             " (frame t is compared only with frames r < t - " + std::to_string(min_gap) + ")");
}

std::vector<Pose2> loadPositions(const std::filesystem::path& path, size_t num_frames,
                                 bool* has_theta) {
  std::vector<Pose2> poses(num_frames);
  std::vector<size_t> line_of(num_frames, 0);  // 0: no row yet
  const std::vector<CsvRow> rows = readCsv(path);
  const CsvRow* first = nullptr;  // theta must be given as on the first row
  for (const CsvRow& row : rows) {
    csvMaxColumns(path, row, 4, "frame,x,y[,theta]");
    const size_t f = csvIndex(path, row, 0, num_frames, "frame");
    const std::string at = path.string() + ":" + std::to_string(row.line) + ": ";
    if (line_of[f] != 0) {
      throwInput(at + "frame " + std::to_string(f) + " is given twice (lines " + std::to_string(line_of[f]) +
                 " and " + std::to_string(row.line) + ")");
    }
    line_of[f] = row.line;
    poses[f].x = csvNumber(path, row, 1);
    poses[f].y = csvNumber(path, row, 2);
    if (!first) first = &row;
    const bool theta = row.fields.size() > 3;
    if (theta != (first->fields.size() > 3)) {
      throwInput(at + (theta ? "gives theta, but line " : "has no theta, but line ") +
                 std::to_string(first->line) + " " + (theta ? "does not" : "does") +
                 "; give theta on every row or on none");
    }
    if (theta) poses[f].theta = csvNumber(path, row, 3);
  }
  for (size_t f = 0; f < num_frames; ++f) {
    if (line_of[f] == 0) throwInput(path.string() + ": no position for frame " + std::to_string(f));
  }
  if (has_theta) *has_theta = first && first->fields.size() > 3;
  return poses;
}

GroundTruth revisitsFromPoses(const std::vector<Pose2>& poses, double radius, size_t min_gap,
                              double max_heading_diff) {
  GroundTruth gt(poses.size(), poses.size());
  const double r2 = radius * radius;
  for (size_t t = min_gap + 1; t < poses.size(); ++t) {
    for (size_t r = 0; r + min_gap < t; ++r) {
      double dx = poses[t].x - poses[r].x;
      double dy = poses[t].y - poses[r].y;
      if (dx * dx + dy * dy > r2) continue;
      if (max_heading_diff >= 0) {
        double d = std::remainder(poses[t].theta - poses[r].theta, 2 * std::numbers::pi);
        if (std::abs(d) > max_heading_diff) continue;
      }
      gt.add(static_cast<uint32_t>(t), static_cast<uint32_t>(r));
    }
  }
  return gt;
}

}  // namespace ratvision::datasets
