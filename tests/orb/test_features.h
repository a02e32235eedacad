#pragma once

// Hand-made and random binary feature sets for the ORB tests.

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include <opencv2/core.hpp>

#include "descriptors/descriptor.h"

namespace ratvision::testing {

/// A 32-byte row with bits [0, n) set.
inline cv::Mat bitsRow(int n) {
  cv::Mat r(1, 32, CV_8UC1, cv::Scalar(0));
  for (int b = 0; b < n; ++b) r.at<uint8_t>(0, b / 8) |= static_cast<uint8_t>(1u << (b % 8));
  return r;
}

inline cv::Mat rowsWithBits(const std::vector<int>& counts) {
  cv::Mat m;
  for (int n : counts) m.push_back(bitsRow(n));
  return m;
}

inline cv::Mat randomRows(std::mt19937& rng, int n) {
  cv::Mat m(n, 32, CV_8UC1);
  std::uniform_int_distribution<int> byte(0, 255);
  for (int i = 0; i < n; ++i)
    for (int c = 0; c < 32; ++c) m.at<uint8_t>(i, c) = static_cast<uint8_t>(byte(rng));
  return m;
}

/// A feature set with keypoints on a grid (positions matter only for the
/// geometric check).
inline descriptors::FeatureSet featureSet(const cv::Mat& rows) {
  descriptors::FeatureSet f;
  f.descriptors = rows.empty() ? cv::Mat(0, 32, CV_8UC1) : rows.clone();
  for (int i = 0; i < rows.rows; ++i)
    f.keypoints.emplace_back(static_cast<float>(10 + (i % 20) * 7), static_cast<float>(10 + (i / 20) * 7), 31.f);
  return f;
}

/// A noisy revisit of a set: `flips` random bits flipped per row, a share
/// `drop` of rows removed and as many random rows added, in shuffled order.
inline descriptors::FeatureSet perturb(const descriptors::FeatureSet& f, std::mt19937& rng, int flips, double drop) {
  std::uniform_int_distribution<int> bit(0, 255);
  std::uniform_real_distribution<double> u(0, 1);
  cv::Mat rows;
  for (int i = 0; i < f.descriptors.rows; ++i) {
    if (u(rng) < drop) {
      rows.push_back(randomRows(rng, 1));
      continue;
    }
    cv::Mat r = f.descriptors.row(i).clone();
    for (int k = 0; k < flips; ++k) {
      const int b = bit(rng);
      r.at<uint8_t>(0, b / 8) ^= static_cast<uint8_t>(1u << (b % 8));
    }
    rows.push_back(r);
  }
  std::vector<int> order(static_cast<size_t>(rows.rows));
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::shuffle(order.begin(), order.end(), rng);
  cv::Mat shuffled;
  for (int i : order) shuffled.push_back(rows.row(i));
  return featureSet(shuffled);
}

/// Reference rules written out plainly, independent of matching/: the
/// Hamming distance of row i of a and row j of b, 64 bits at a time.
inline int plainHamming(const cv::Mat& a, int i, const cv::Mat& b, int j) {
  uint64_t x[4], y[4];
  std::memcpy(x, a.ptr<uint8_t>(i), 32);
  std::memcpy(y, b.ptr<uint8_t>(j), 32);
  int d = 0;
  for (int w = 0; w < 4; ++w) d += std::popcount(x[w] ^ y[w]);
  return d;
}

/// Accepted matches of query rows against stored rows: nearest stored row
/// (ties: lowest index), rejected by the ratio test when ratio < 1 and a
/// second row exists and !(d1 < ratio * d2), by d1 > max_hamming, and, with
/// mutual, unless the query row is also that stored row's nearest (ties:
/// lowest index).
inline size_t plainMatchCount(const cv::Mat& q, const cv::Mat& s, double ratio, bool mutual, int max_hamming) {
  std::vector<int> d(static_cast<size_t>(q.rows) * static_cast<size_t>(s.rows));
  auto at = [&](int i, int j) -> int& { return d[static_cast<size_t>(i) * static_cast<size_t>(s.rows) + j]; };
  for (int i = 0; i < q.rows; ++i)
    for (int j = 0; j < s.rows; ++j) at(i, j) = plainHamming(q, i, s, j);
  size_t count = 0;
  for (int i = 0; i < q.rows; ++i) {
    int best = -1, d1 = std::numeric_limits<int>::max(), d2 = d1;
    for (int j = 0; j < s.rows; ++j) {
      if (at(i, j) < d1) {
        d2 = d1;
        d1 = at(i, j);
        best = j;
      } else if (at(i, j) < d2) {
        d2 = at(i, j);
      }
    }
    if (best < 0) continue;
    if (ratio < 1 && s.rows > 1 && !(d1 < ratio * d2)) continue;
    if (d1 > max_hamming) continue;
    if (mutual) {
      int back = -1, db = std::numeric_limits<int>::max();
      for (int k = 0; k < q.rows; ++k) {
        if (at(k, best) < db) {
          db = at(k, best);
          back = k;
        }
      }
      if (back != i) continue;
    }
    ++count;
  }
  return count;
}

/// d = 1 - m / sqrt(n_q * n_s), clamped to [0, 1]; 1 for an empty set.
inline double plainDistance(size_t m, size_t n_q, size_t n_s) {
  if (n_q == 0 || n_s == 0) return 1.0;
  return std::clamp(1.0 - static_cast<double>(m) / std::sqrt(static_cast<double>(n_q) * static_cast<double>(n_s)),
                    0.0, 1.0);
}

}  // namespace ratvision::testing
