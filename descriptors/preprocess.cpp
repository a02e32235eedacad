#include "descriptors/preprocess.h"

#include <algorithm>
#include <cmath>

#include "common/error.h"

namespace ratvision::descriptors {

cv::Rect Crop::resolve(cv::Size size, const std::string& where) const {
  int xmax = x_max < 0 ? size.width : x_max;
  int ymax = y_max < 0 ? size.height : y_max;
  auto fail = [&](const char* key, int value, int limit) {
    throwConfig(where + ": key '" + key + "' = " + std::to_string(value) +
                " lies outside the image (" + std::to_string(size.width) + "x" +
                std::to_string(size.height) + "; valid range [0, " + std::to_string(limit) + "])");
  };
  if (x_min < 0 || x_min >= size.width) fail("image_crop_x_min", x_min, size.width - 1);
  if (y_min < 0 || y_min >= size.height) fail("image_crop_y_min", y_min, size.height - 1);
  if (xmax > size.width || xmax <= x_min) fail("image_crop_x_max", xmax, size.width);
  if (ymax > size.height || ymax <= y_min) fail("image_crop_y_max", ymax, size.height);
  return cv::Rect(x_min, y_min, xmax - x_min, ymax - y_min);
}

std::vector<double> blockMeans(const cv::Mat& image, const cv::Rect& box, int x_cells,
                               int y_cells) {
  CV_Assert(image.depth() == CV_8U && (image.channels() == 1 || image.channels() == 3));
  const int bx = box.width / x_cells;
  const int by = box.height / y_cells;
  const int channels = image.channels();
  std::vector<double> cells(static_cast<size_t>(x_cells) * y_cells, 0.0);
  // Integer sums are exact, so the division order alone fixes the result:
  // sum / (255 * channels) / (block area), as OpenRatSLAM divides.
  std::vector<long> column_sums(static_cast<size_t>(x_cells));
  for (int cy = 0; cy < y_cells; ++cy) {
    std::fill(column_sums.begin(), column_sums.end(), 0L);
    for (int y = box.y + cy * by; y < box.y + (cy + 1) * by; ++y) {
      const uint8_t* row = image.ptr<uint8_t>(y) + static_cast<size_t>(box.x) * channels;
      for (int cx = 0; cx < x_cells; ++cx) {
        const uint8_t* p = row + static_cast<size_t>(cx) * bx * channels;
        long s = 0;
        for (int i = 0; i < bx * channels; ++i) s += p[i];
        column_sums[cx] += s;
      }
    }
    for (int cx = 0; cx < x_cells; ++cx) {
      double v = static_cast<double>(column_sums[cx]);
      v /= 255.0 * channels;
      v /= bx * by;
      cells[static_cast<size_t>(cy) * x_cells + cx] = v;
    }
  }
  return cells;
}

void globalNormalise(std::vector<double>& cells, double target) {
  double avg = 0;
  for (double v : cells) avg += v;
  avg /= static_cast<double>(cells.size());
  for (double& v : cells) v = std::max(0.0, std::min(v * target / avg, 1.0));
}

void sumNormalise(std::vector<double>& cells) {
  double sum = 0;
  for (double v : cells) sum += v;
  if (sum <= 0) return;
  for (double& v : cells) v /= sum;
}

void patchNormalise(std::vector<double>& cells, int rows, int cols, int p, double min_std) {
  const std::vector<double> in = cells;
  const double total = static_cast<double>((2 * p + 1) * (2 * p + 1));
  auto at = [&](int x, int y) {
    return in[static_cast<size_t>(std::clamp(y, 0, rows - 1)) * cols + std::clamp(x, 0, cols - 1)];
  };
  for (int x = 0; x < cols; ++x) {
    for (int y = 0; y < rows; ++y) {
      // Window sums in OpenRatSLAM's order (x outer, y inner) so the doubles agree.
      double sum = 0;
      for (int px = x - p; px <= x + p; ++px)
        for (int py = y - p; py <= y + p; ++py) sum += at(px, py);
      const double mean = sum / total;
      double sq = 0;
      for (int px = x - p; px <= x + p; ++px)
        for (int py = y - p; py <= y + p; ++py) sq += (at(px, py) - mean) * (at(px, py) - mean);
      const double sd = std::sqrt(sq / total);
      double& out = cells[static_cast<size_t>(y) * cols + x];
      if (sd < min_std) {
        out = 0.5;
      } else {
        out = std::max(0.0, std::min(1.0, ((at(x, y) - mean) / sd + 3.0) / 6.0));
      }
    }
  }
}

}  // namespace ratvision::descriptors
