#include "matching/feature_matching.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include <opencv2/calib3d.hpp>

#include "common/error.h"

namespace ratvision::matching {
namespace {

constexpr int kRowBytes = 32;

struct Word4 {
  uint64_t w[4];
};

inline Word4 load(const uint8_t* p) {
  Word4 r;
  std::memcpy(r.w, p, sizeof r.w);
  return r;
}

// Nearest and second-nearest stored row per query row, and nearest query row
// per stored row, in one pass over the n_q x n_s distance matrix.
struct Scan {
  std::vector<int> row_best, row_d1, row_d2;  // per query row
  std::vector<int> col_best, col_d1;          // per stored row
};

__attribute__((always_inline)) inline int dist(const Word4& a, const Word4& b) {
  return __builtin_popcountll(a.w[0] ^ b.w[0]) + __builtin_popcountll(a.w[1] ^ b.w[1]) +
         __builtin_popcountll(a.w[2] ^ b.w[2]) + __builtin_popcountll(a.w[3] ^ b.w[3]);
}

__attribute__((always_inline)) inline void scanBody(const uint8_t* q, int n_q, const uint8_t* s, int n_s,
                                                    Scan& out) {
  constexpr int kInf = std::numeric_limits<int>::max();
  for (int i = 0; i < n_q; ++i) {
    const Word4 a = load(q + static_cast<size_t>(i) * kRowBytes);
    int best = -1, d1 = kInf, d2 = kInf;
    for (int j = 0; j < n_s; ++j) {
      const int d = dist(a, load(s + static_cast<size_t>(j) * kRowBytes));
      if (d < d1) {
        d2 = d1;
        d1 = d;
        best = j;
      } else if (d < d2) {
        d2 = d;
      }
      if (d < out.col_d1[j]) {
        out.col_d1[j] = d;
        out.col_best[j] = i;
      }
    }
    out.row_best[i] = best;
    out.row_d1[i] = d1;
    out.row_d2[i] = d2;
  }
}

// The same loop compiled with the popcnt instruction, used after a CPU check.
__attribute__((target("popcnt"))) void scanPopcnt(const uint8_t* q, int n_q, const uint8_t* s, int n_s,
                                                  Scan& out) {
  scanBody(q, n_q, s, n_s, out);
}
void scanGeneric(const uint8_t* q, int n_q, const uint8_t* s, int n_s, Scan& out) {
  scanBody(q, n_q, s, n_s, out);
}

const bool kHasPopcnt = [] {
  __builtin_cpu_init();
  return __builtin_cpu_supports("popcnt") != 0;
}();

void checkRows(const cv::Mat& m, const char* which) {
  if (m.empty()) return;
  if (m.type() != CV_8UC1 || m.cols != kRowBytes || !m.isContinuous()) {
    throwInput(std::string("feature matching: ") + which + " descriptors must be continuous N x 32 CV_8U, got " +
               std::to_string(m.rows) + " x " + std::to_string(m.cols) + " of type " + std::to_string(m.type()));
  }
}

}  // namespace

int hamming32(const uint8_t* a, const uint8_t* b) { return dist(load(a), load(b)); }

std::vector<cv::DMatch> matchFeatures(const cv::Mat& query, const cv::Mat& stored,
                                      const descriptors::FeatureMatching& options) {
  checkRows(query, "query");
  checkRows(stored, "stored");
  std::vector<cv::DMatch> out;
  if (query.empty() || stored.empty()) return out;
  const int n_q = query.rows, n_s = stored.rows;
  Scan scan;
  scan.row_best.resize(n_q);
  scan.row_d1.resize(n_q);
  scan.row_d2.resize(n_q);
  scan.col_best.assign(n_s, -1);
  scan.col_d1.assign(n_s, std::numeric_limits<int>::max());
  (kHasPopcnt ? scanPopcnt : scanGeneric)(query.ptr<uint8_t>(), n_q, stored.ptr<uint8_t>(), n_s, scan);
  const bool use_ratio = options.ratio < 1.0;
  for (int i = 0; i < n_q; ++i) {
    const int j = scan.row_best[i];
    const int d1 = scan.row_d1[i], d2 = scan.row_d2[i];
    if (use_ratio && d2 != std::numeric_limits<int>::max() &&
        !(static_cast<double>(d1) < options.ratio * static_cast<double>(d2)))
      continue;
    if (d1 > options.max_hamming) continue;
    if (options.mutual && scan.col_best[j] != i) continue;
    out.emplace_back(i, j, static_cast<float>(d1));
  }
  return out;
}

double featureDistance(size_t matches, size_t n_query, size_t n_stored) {
  if (n_query == 0 || n_stored == 0) return 1.0;
  const double d = 1.0 - static_cast<double>(matches) /
                             std::sqrt(static_cast<double>(n_query) * static_cast<double>(n_stored));
  return std::clamp(d, 0.0, 1.0);
}

size_t geometricInliers(const std::vector<cv::Point2f>& query_points,
                        const std::vector<cv::Point2f>& stored_points,
                        const std::vector<cv::DMatch>& matches, double threshold) {
  if (matches.size() < 8) return 0;
  std::vector<cv::Point2f> a, b;
  a.reserve(matches.size());
  b.reserve(matches.size());
  for (const cv::DMatch& m : matches) {
    if (static_cast<size_t>(m.queryIdx) >= query_points.size() ||
        static_cast<size_t>(m.trainIdx) >= stored_points.size())
      throwInput("geometric check: a feature set has fewer keypoints than descriptors");
    a.push_back(query_points[m.queryIdx]);
    b.push_back(stored_points[m.trainIdx]);
  }
  cv::Mat mask;
  const cv::Mat f = cv::findFundamentalMat(a, b, cv::FM_RANSAC, threshold, 0.99, mask);
  if (f.empty() || mask.empty()) return 0;
  return static_cast<size_t>(cv::countNonZero(mask));
}

}  // namespace ratvision::matching
