#include "descriptors/preprocess.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <memory>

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

namespace {

// Window sums kept as an unevaluated pair hi + lo, about twice a double's
// precision: n * sum(x^2) - sum(x)^2 then keeps the variance of a window
// whose mean is far from zero (1e6 + small, or a dark window in a bright
// frame), where the textbook E[x^2] - E[x]^2 in doubles cancels it away.

// x with its low 27 significand bits cleared. x = top(x) + (x - top(x))
// exactly, in 26 and 27 significant bits, so products of the parts are exact
// (no fused multiply-add needed, and contraction cannot change them).
inline double top(double x) {
  constexpr uint64_t kLow27 = (uint64_t{1} << 27) - 1;
  return std::bit_cast<double>(std::bit_cast<uint64_t>(x) & ~kLow27);
}

// hi + a, exactly, as hi + (the rounding error added to lo): Knuth's TwoSum.
inline void addTo(double& hi, double& lo, double a) {
  const double s = hi + a;
  const double b = s - hi;
  lo += (hi - (s - b)) + (a - b);
  hi = s;
}

// Sums over the clamped window [i - p, i + p] of each of `count` lines of n
// values, `along` apart within a line and `across` apart between lines, by
// sliding: O(n + p) per line. The lines advance together (inner loop over
// lines), so their sums are independent chains the CPU overlaps or
// vectorises. Without kLo the input's lo parts are zero.
template <bool kLo>
void windowSums(const double* __restrict hi, const double* __restrict lo, int count, int n,
                size_t along, size_t across, int p, double* __restrict out_hi,
                double* __restrict out_lo) {
  auto at = [&](int i) { return static_cast<size_t>(std::clamp(i, 0, n - 1)) * along; };
  for (int k = 0; k < count; ++k) out_hi[k * across] = out_lo[k * across] = 0.0;
  for (int i = -p; i <= p; ++i) {
    const size_t c = at(i);
    for (int k = 0; k < count; ++k) {
      const size_t o = k * across;
      addTo(out_hi[o], out_lo[o], hi[c + o]);
      if constexpr (kLo) out_lo[o] += lo[c + o];
    }
  }
  for (int i = 1; i < n; ++i) {
    const size_t in = at(i + p), out = at(i - 1 - p), prev = (i - 1) * along, cur = i * along;
    for (int k = 0; k < count; ++k) {
      const size_t o = k * across;
      // The step in - out, exactly as d + e, then added to the running sum.
      const double d = hi[in + o] - hi[out + o];
      const double b = d - hi[in + o];
      double e = (hi[in + o] - (d - b)) + (-hi[out + o] - b);
      if constexpr (kLo) e += lo[in + o] - lo[out + o];
      const double s = out_hi[prev + o] + d;
      const double bs = s - out_hi[prev + o];
      e += (out_hi[prev + o] - (s - bs)) + (d - bs);
      out_hi[cur + o] = s;
      out_lo[cur + o] = out_lo[prev + o] + e;
    }
  }
}

}  // namespace

void patchNormalise(std::vector<double>& cells, int rows, int cols, int p, double min_std) {
  CV_Assert(rows > 0 && cols > 0 && p > 0 && cells.size() == static_cast<size_t>(rows) * cols);
  const size_t n = cells.size();
  const std::unique_ptr<double[]> buf(new double[8 * n]);  // each element is written before it is read
  double* sq_hi = buf.get();
  double* sq_lo = sq_hi + n;
  for (size_t i = 0; i < n; ++i) {
    // x^2 = t^2 + 2tu + u^2 with t = top(x), u = x - t: the first two exact.
    const double t = top(cells[i]), u = cells[i] - t;
    sq_hi[i] = t * t;
    sq_lo[i] = u * u;
    addTo(sq_hi[i], sq_lo[i], 2 * t * u);
  }
  // Rows, then columns of the row sums: each window is a clamped box.
  double* r1_hi = sq_lo + n;
  double* r1_lo = r1_hi + n;
  double* r2_hi = r1_lo + n;
  double* r2_lo = r2_hi + n;
  double* s1_hi = r2_lo + n;
  double* s1_lo = s1_hi + n;
  double* s2_hi = sq_hi;  // the squares are no longer needed then
  double* s2_lo = sq_lo;
  const auto ucols = static_cast<size_t>(cols);
  windowSums<false>(cells.data(), nullptr, rows, cols, 1, ucols, p, r1_hi, r1_lo);
  windowSums<true>(sq_hi, sq_lo, rows, cols, 1, ucols, p, r2_hi, r2_lo);
  windowSums<true>(r1_hi, r1_lo, cols, rows, ucols, 1, p, s1_hi, s1_lo);
  windowSums<true>(r2_hi, r2_lo, cols, rows, ucols, 1, p, s2_hi, s2_lo);
  const double total = static_cast<double>((2 * p + 1) * (2 * p + 1));
  for (size_t i = 0; i < n; ++i) {
    // n^2 var = n S2 - S1^2, from exact products of the split parts.
    const double t = top(s2_hi[i]), u = s2_hi[i] - t;
    const double c = top(s1_hi[i]), d = s1_hi[i] - c;
    const double num = ((total * t - c * c) + (total * u - 2 * c * d)) +
                       (total * s2_lo[i] - 2 * s1_hi[i] * s1_lo[i] - d * d);
    const double sd = std::sqrt(std::max(0.0, num) / (total * total));
    const double mean = (s1_hi[i] + s1_lo[i]) / total;
    // Both sides computed, then selected: the loop vectorises.
    const double z = std::max(0.0, std::min(1.0, ((cells[i] - mean) / sd + 3.0) / 6.0));
    cells[i] = sd < min_std ? 0.5 : z;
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
