#include "descriptors/preprocess.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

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

cv::Mat1f resizedGrey(const cv::Mat& image, cv::Size size) {
  if (image.empty() || image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3))
    throwInput("resizedGrey: expected a non-empty 8-bit grey or BGR image");
  cv::Mat small = image;
  if (image.size() != size) cv::resize(image, small, size, 0, 0, cv::INTER_AREA);
  cv::Mat1f grey(size);
  if (small.channels() == 1) {
    small.convertTo(grey, CV_32F, 1.0 / 255.0);
  } else {
    for (int y = 0; y < size.height; ++y) {
      const uint8_t* p = small.ptr<uint8_t>(y);
      float* g = grey.ptr<float>(y);
      for (int x = 0; x < size.width; ++x)
        g[x] = static_cast<float>(p[3 * x] + p[3 * x + 1] + p[3 * x + 2]) / (3.0f * 255.0f);
    }
  }
  return grey;
}

double standardise(cv::Mat1f& image, double min_std) {
  double sum = 0, sum2 = 0;
  for (int y = 0; y < image.rows; ++y) {
    const float* p = image.ptr<float>(y);
    for (int x = 0; x < image.cols; ++x) sum += p[x];
  }
  const double n = static_cast<double>(image.total());
  const double mean = sum / n;
  for (int y = 0; y < image.rows; ++y) {
    const float* p = image.ptr<float>(y);
    for (int x = 0; x < image.cols; ++x) sum2 += (p[x] - mean) * (p[x] - mean);
  }
  const double std = std::sqrt(sum2 / n);
  const double scale = 1.0 / std::max(std, min_std);
  image.convertTo(image, CV_32F, scale, -mean * scale);
  return std;
}

namespace {

// One pixel's share of one cell along an axis of n pixels and `cells` cells.
struct Tap {
  int pixel;
  int cell;
  double weight;
};

// In units of 1/(n * cells) of the axis, pixel i spans [i * cells, (i + 1) *
// cells) and cell c spans [c * n, (c + 1) * n): integer overlaps, exact weights.
std::vector<Tap> areaTaps(int n, int cells) {
  std::vector<Tap> taps;
  for (int i = 0; i < n; ++i) {
    const long lo = static_cast<long>(i) * cells;
    const long hi = lo + cells;
    for (long c = lo / n; c < cells && c * n < hi; ++c) {
      const long overlap = std::min(hi, (c + 1) * n) - std::max(lo, c * n);
      if (overlap > 0) taps.push_back({i, static_cast<int>(c), static_cast<double>(overlap) / n});
    }
  }
  return taps;
}

}  // namespace

std::vector<double> areaMeans(const cv::Mat1f& map, int x_cells, int y_cells) {
  CV_Assert(!map.empty() && x_cells > 0 && y_cells > 0);
  const std::vector<Tap> xt = areaTaps(map.cols, x_cells);
  const std::vector<Tap> yt = areaTaps(map.rows, y_cells);
  std::vector<double> cells(static_cast<size_t>(x_cells) * y_cells, 0.0);
  std::vector<double> row_cells(static_cast<size_t>(x_cells));
  size_t k = 0;  // yt is sorted by pixel row
  for (int y = 0; y < map.rows; ++y) {
    std::fill(row_cells.begin(), row_cells.end(), 0.0);
    const float* p = map.ptr<float>(y);
    for (const Tap& t : xt) row_cells[t.cell] += t.weight * p[t.pixel];
    for (; k < yt.size() && yt[k].pixel == y; ++k) {
      double* out = cells.data() + static_cast<size_t>(yt[k].cell) * x_cells;
      for (int cx = 0; cx < x_cells; ++cx) out[cx] += yt[k].weight * row_cells[cx];
    }
  }
  return cells;
}

}  // namespace ratvision::descriptors
