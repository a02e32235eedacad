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
/// window has a standard deviation below min_std becomes 0.5. The window
/// sums slide along rows and then columns (O(1) per cell for any p >= 1) in
/// twice a double's precision, so the values equal the direct (2p+1)^2 sums
/// of OpenRatSLAM to rounding (docs/descriptors.md).
void patchNormalise(std::vector<double>& cells, int rows, int cols, int p, double min_std);

/// Grey value / 255 (a colour pixel's grey value is (R + G + B) / 3) of an
/// 8-bit grey or BGR image resized to `size` with area averaging (bilinear
/// when enlarging). A colour image is resized before the channels are
/// averaged, which is cheaper and equal up to the 8-bit rounding of the
/// resize. An image already of that size is not resampled.
cv::Mat1f resizedGrey(const cv::Mat& image, cv::Size size);

/// Shifts and scales to zero mean and unit variance (population standard
/// deviation); the divisor is max(std, min_std) so a nearly uniform image
/// stays near zero instead of amplifying its noise. Returns the std.
double standardise(cv::Mat1f& image, double min_std);

/// Area-weighted means of a float map over x_cells x y_cells equal cells
/// covering the whole map, row-major (a pixel straddling two cells counts in
/// each by the fraction it overlaps). When the map size is a multiple of the
/// cell counts this is the plain block mean.
std::vector<double> areaMeans(const cv::Mat1f& map, int x_cells, int y_cells);

}  // namespace ratvision::descriptors
