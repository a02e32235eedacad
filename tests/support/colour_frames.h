#pragma once

// Colour frames for tests of the grey conversion.

#include <cstdint>
#include <random>

#include <opencv2/core.hpp>

namespace ratvision::testing {

/// A BGR image whose channel mean is exactly `t` at every pixel while the
/// channels differ from it (and from each other) by offsets that vary from
/// pixel to pixel and sum to zero: any grey rule other than (R + G + B) / 3
/// (one channel, other weights) sees a different image, and not merely one
/// with another gain or offset, which standardising would remove. `t` must
/// lie in [40, 215] so that every channel stays in [0, 255].
inline cv::Mat3b colourWithMean(const cv::Mat1b& t, unsigned seed) {
  static const int kOffsets[4][3] = {{-40, 30, 10}, {20, -30, 10}, {0, 25, -25}, {-15, -15, 30}};
  std::mt19937 rng(seed);
  cv::Mat3b c(t.size());
  for (int y = 0; y < t.rows; ++y)
    for (int x = 0; x < t.cols; ++x) {
      const int* d = kOffsets[rng() % 4];
      for (int k = 0; k < 3; ++k) c(y, x)[k] = static_cast<uint8_t>(t(y, x) + d[k]);
    }
  return c;
}

}  // namespace ratvision::testing
