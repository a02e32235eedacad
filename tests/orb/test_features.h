#pragma once

// Hand-made and random binary feature sets for the ORB tests.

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

}  // namespace ratvision::testing
