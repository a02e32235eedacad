#pragma once

// The exact comparison of two binary feature sets (ORB): Hamming matches
// that pass the Lowe ratio test and/or the mutual (cross) check, counted and
// turned into a distance in [0, 1] where lower is better.

#include <vector>

#include <opencv2/core.hpp>

#include "descriptors/descriptor.h"

namespace ratvision::matching {

/// Accepted matches from query rows to stored rows (both N x 32, CV_8U).
/// Each query row i takes its nearest stored row j (lowest Hamming distance,
/// ties: lowest j). It is accepted when
///  - ratio test (options.ratio < 1): d1 < ratio * d2, d2 the second-nearest
///    distance (a stored set of one row has no d2 and passes), and
///  - mutual (options.mutual): i is also j's nearest query row (ties: lowest i).
///  - and always d1 <= options.max_hamming.
/// Returned in ascending queryIdx; distance is the Hamming distance in bits.
/// Either set empty: no matches. Rows other than 32 bytes of CV_8U: input error.
std::vector<cv::DMatch> matchFeatures(const cv::Mat& query, const cv::Mat& stored,
                                      const descriptors::FeatureMatching& options);

/// The template distance from m accepted matches between sets of n_query and
/// n_stored features: d = 1 - m / sqrt(n_query * n_stored), clamped to
/// [0, 1]; 1 when either set is empty. Symmetric, 0 for two identical sets
/// with mutual matching, and a set of few features cannot look close to a
/// rich one (m <= min(n_q, n_t), so d >= 1 - sqrt(min / max)).
double featureDistance(size_t matches, size_t n_query, size_t n_stored);

/// Matches that survive a RANSAC fundamental-matrix fit
/// (cv::findFundamentalMat, FM_RANSAC, confidence 0.99, `threshold` pixels
/// from the epipolar line); 0 with fewer than 8 matches or no fit.
size_t geometricInliers(const std::vector<cv::Point2f>& query_points,
                        const std::vector<cv::Point2f>& stored_points,
                        const std::vector<cv::DMatch>& matches, double threshold);

/// Hamming distance between two 32-byte rows, bits.
int hamming32(const uint8_t* a, const uint8_t* b);

}  // namespace ratvision::matching
