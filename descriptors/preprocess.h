#pragma once

// Preprocessing shared by the holistic descriptors: crop, block averaging of
// grey values and the normalisations of OpenRatSLAM's visual templates.

#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace ratvision::descriptors {

/// A crop box in pixels, [x_min, x_max) x [y_min, y_max); -1 for a max means
/// the image's width or height.
struct Crop {
  int x_min = 0;
  int x_max = -1;
  int y_min = 0;
  int y_max = -1;
  /// The box for an image of this size; throws a config error naming the
  /// key when it lies outside the image or is empty.
  cv::Rect resolve(cv::Size size, const std::string& where) const;
};

/// Means of grey / 255 over x_cells x y_cells blocks of the box, row-major.
/// A colour pixel's grey value is (R + G + B) / 3. The block size is the box
/// size divided by the cell count (integer); leftover pixels are dropped.
std::vector<double> blockMeans(const cv::Mat& image, const cv::Rect& box, int x_cells,
                               int y_cells);

/// Scales so the mean equals `target`, then clips to [0, 1].
void globalNormalise(std::vector<double>& cells, double target);

/// Scales so the cells sum to one (left unchanged when they sum to zero).
void sumNormalise(std::vector<double>& cells);

/// Patch normalisation of a rows x cols grid with radius p: each cell becomes
/// its z-score over the (2p+1)^2 window (clamped borders, population standard
/// deviation) mapped to (z + 3) / 6 and clipped to [0, 1]; a cell whose
/// window has a standard deviation below min_std becomes 0.5.
void patchNormalise(std::vector<double>& cells, int rows, int cols, int p, double min_std);

}  // namespace ratvision::descriptors
