#include "descriptors/gabor_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "descriptors/factories.h"
#include "descriptors/preprocess.h"

namespace ratvision::descriptors {
namespace {

constexpr double kPoolRadiusSigmas = 3.0;  // the receptive field is cut at 3 s
constexpr int kMaxImageSide = 4096;

// One axis of the grid: cell count and centre of cell 0 (image coordinates).
void placeAxis(int image_side, int margin, int spacing, int& count, double& first) {
  const int valid = image_side - 2 * margin;
  count = valid / spacing;
  const double leftover = valid - count * spacing;
  first = margin + leftover / 2.0 + (spacing - 1) / 2.0;
}

// One axis of the receptive field: the sampled Gaussian exp(-d^2 / (2 s^2)) /
// sqrt(2 pi s^2) at d = k - frac for k in [-radius, radius], 0 beyond |d| = 3 s.
std::vector<float> axisWeights(double frac, double s, int radius) {
  std::vector<float> w(static_cast<size_t>(2 * radius + 1), 0.0f);
  const double norm = 1.0 / std::sqrt(2.0 * std::numbers::pi * s * s);
  for (int k = -radius; k <= radius; ++k) {
    const double d = k - frac;
    if (std::abs(d) <= kPoolRadiusSigmas * s)
      w[static_cast<size_t>(k + radius)] =
          static_cast<float>(norm * std::exp(-d * d / (2.0 * s * s)));
  }
  return w;
}

cv::Mat toByte(const cv::Mat1f& m, double lo, double hi) {
  cv::Mat u8;
  const double scale = hi > lo ? 255.0 / (hi - lo) : 0.0;
  m.convertTo(u8, CV_8U, scale, -lo * scale);
  return u8;
}

cv::Mat enlarge(const cv::Mat& m, int factor) {
  cv::Mat big;
  cv::resize(m, big, cv::Size(m.cols * factor, m.rows * factor), 0, 0, cv::INTER_NEAREST);
  return big;
}

}  // namespace

int GaborGridOptions::kernelSize(int scale) const {
  const int half = (filter_size - 1) / 2;
  return 2 * static_cast<int>(std::lround(half * std::pow(scale_factor, scale))) + 1;
}

void GaborGridOptions::check(const std::string& where) const {
  constexpr double kBig = 1e9;
  checkRange(where, "image_width", image_width, 3, kMaxImageSide);
  checkRange(where, "image_height", image_height, 3, kMaxImageSide);
  checkRange(where, "min_std", min_std, 1e-9, 1.0);
  checkRange(where, "filter_size", filter_size, 3, std::min(image_width, image_height));
  if (filter_size % 2 == 0)
    throwConfig(where + ": key 'filter_size' = " + std::to_string(filter_size) +
                " must be odd (valid: odd integers in [3, " +
                std::to_string(std::min(image_width, image_height)) + "])");
  if (!(sigma > 0) || sigma > kBig)
    throwConfig(where + ": key 'sigma' = " + Json(sigma).dump() + " must be in (0, 1e9] pixels");
  if (!(frequency > 0) || frequency > std::numbers::pi)
    throwConfig(where + ": key 'frequency' = " + Json(frequency).dump() +
                " must be in (0, pi] rad/pixel");
  checkRange(where, "orientations", orientations, 1, 32);
  checkRange(where, "scales", scales, 1, 8);
  checkRange(where, "scale_factor", scale_factor, 1.0, 8.0);
  if (!(gamma >= 0 && gamma < 1))
    throwConfig(where + ": key 'gamma' = " + Json(gamma).dump() + " is out of range [0, 1)");
  checkRange(where, "delta", delta, 0.0, kBig);
  if (!(receptive_field > 0) || receptive_field > kBig)
    throwConfig(where + ": key 'receptive_field' = " + Json(receptive_field).dump() +
                " must be in (0, 1e9] pixels");
  checkRange(where, "d_max", d_max, 0.0, std::numeric_limits<double>::max());
  if (!(epsilon > 0) || epsilon > kBig)
    throwConfig(where + ": key 'epsilon' = " + Json(epsilon).dump() + " must be in (0, 1e9]");
  checkRange(where, "expectation_window", expectation_window, 0, std::numeric_limits<int>::max());
  checkRange(where, "blank_threshold", blank_threshold, 0.0, 1.0);
  // The largest kernel must leave a valid region at least one cell wide.
  const int largest = kernelSize(scales - 1);
  const int valid_w = image_width - (largest - 1);
  const int valid_h = image_height - (largest - 1);
  if (valid_w < 1 || valid_h < 1)
    throwConfig(where + ": the largest kernel (" + std::to_string(largest) +
                " pixels, keys 'filter_size', " + "'scales', 'scale_factor') does not fit the " +
                std::to_string(image_width) + "x" + std::to_string(image_height) + " image");
  checkRange(where, "spacing", spacing, 1, std::min(valid_w, valid_h));
}

cv::Mat1f oddGaborKernel(int size, double sigma, double omega, double theta) {
  cv::Mat1f k(size, size);
  const int half = size / 2;
  const double c = std::cos(theta), s = std::sin(theta);
  double energy = 0;
  for (int y = -half; y <= half; ++y)
    for (int x = -half; x <= half; ++x) {
      const double u = -x * s + y * c;
      const double v = std::sin(omega * u) * std::exp(-(x * x + y * y) / (2.0 * sigma * sigma));
      k(y + half, x + half) = static_cast<float>(v);
      energy += v * v;
    }
  if (energy > 0) k *= 1.0 / std::sqrt(energy);
  return k;
}

double competition(double q, double m, double gamma) {
  return std::max(0.0, std::abs(q) - gamma * m) / (1.0 - gamma);
}

GaborGrid::GaborGrid(const GaborGridOptions& options) : options_(options) {
  const GaborGridOptions& o = options_;
  for (int sc = 0; sc < o.scales; ++sc) {
    const double f = std::pow(o.scale_factor, sc);
    for (int l = 0; l < o.orientations; ++l) {
      const double theta = l * std::numbers::pi / o.orientations;
      kernels_.push_back(oddGaborKernel(o.kernelSize(sc), o.sigma * f, o.frequency / f, theta));
    }
  }
  GridLayout& g = layout_;
  g.margin = (o.kernelSize(o.scales - 1) - 1) / 2;
  g.spacing = o.spacing;
  g.layers = o.scales * o.orientations;
  placeAxis(o.image_width, g.margin, o.spacing, g.cols, g.x0);
  placeAxis(o.image_height, g.margin, o.spacing, g.rows, g.y0);
  // Offsets k from floor(centre) with |k - frac| <= 3 s, frac in [0, 1), lie in +-ceil(3 s).
  pool_radius_ = static_cast<int>(std::ceil(kPoolRadiusSigmas * o.receptive_field));
  pool_wx_ = axisWeights(g.x0 - std::floor(g.x0), o.receptive_field, pool_radius_);
  pool_wy_ = axisWeights(g.y0 - std::floor(g.y0), o.receptive_field, pool_radius_);
}

void GaborGrid::checkImageSize(cv::Size size) const {
  if (size.width < 1 || size.height < 1)
    throwInput("gabor_grid: empty image (" + std::to_string(size.width) + "x" +
               std::to_string(size.height) + ")");
}

Comparison GaborGrid::comparison() const {
  ShiftedSad c;
  c.shift = 0;
  c.total = true;
  c.mean_gate = false;
  c.value_max = 1.0;
  c.rows = layout_.layers * layout_.rows;
  c.cols = layout_.cols;
  return c;
}

cv::Mat1f GaborGrid::normalisedInput(const cv::Mat& image) const {
  cv::Mat1f grey = resizedGrey(image, cv::Size(options_.image_width, options_.image_height));
  standardise(grey, options_.min_std);
  return grey;
}

std::vector<cv::Mat1f> GaborGrid::competedResponses(const cv::Mat1f& input) const {
  const int m = layout_.margin;
  const cv::Rect valid(m, m, input.cols - 2 * m, input.rows - 2 * m);
  // Filtered whole, then cut to the valid region, where the border rule
  // never acts. filter2D correlates; the sign does not matter under |q|.
  std::vector<cv::Mat1f> q(kernels_.size());
  cv::Mat full;
  for (size_t i = 0; i < kernels_.size(); ++i) {
    cv::filter2D(input, full, CV_32F, kernels_[i], cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
    q[i] = full(valid).clone();
  }
  const int n = options_.orientations;
  const float gamma = static_cast<float>(options_.gamma);
  const float inv = 1.0f / (1.0f - gamma);
  std::vector<cv::Mat1f> r(q.size());
  for (auto& x : r) x.create(valid.size());
  std::vector<const float*> qp(static_cast<size_t>(n));
  std::vector<float*> rp(static_cast<size_t>(n));
  for (int sc = 0; sc < options_.scales; ++sc) {
    for (int y = 0; y < valid.height; ++y) {
      for (int l = 0; l < n; ++l) {
        qp[l] = q[static_cast<size_t>(sc * n + l)].ptr<float>(y);
        rp[l] = r[static_cast<size_t>(sc * n + l)].ptr<float>(y);
      }
      for (int x = 0; x < valid.width; ++x) {
        float big = 0;
        for (int l = 0; l < n; ++l) big = std::max(big, std::abs(qp[l][x]));
        for (int l = 0; l < n; ++l)
          rp[l][x] = std::max(0.0f, std::abs(qp[l][x]) - gamma * big) * inv;
      }
    }
  }
  return r;
}

DenseDescriptor GaborGrid::pool(const std::vector<cv::Mat1f>& responses) const {
  const GridLayout& g = layout_;
  DenseDescriptor d;
  d.rows = g.layers * g.rows;
  d.cols = g.cols;
  d.values.assign(static_cast<size_t>(d.rows) * d.cols, 0.0);
  const int R = pool_radius_;
  const std::vector<float>& wx = pool_wx_;
  const std::vector<float>& wy = pool_wy_;
  const float delta = static_cast<float>(options_.delta);
  for (int l = 0; l < g.layers; ++l) {
    // H(r - delta) r, computed once per pixel.
    cv::Mat1f t = responses[static_cast<size_t>(l)].clone();
    for (int y = 0; y < t.rows; ++y) {
      float* p = t.ptr<float>(y);
      for (int x = 0; x < t.cols; ++x) p[x] = p[x] >= delta ? p[x] : 0.0f;
    }
    for (int i = 0; i < g.rows; ++i) {
      // Window rows in response coordinates (image minus margin), clipped.
      const int cy = static_cast<int>(std::floor(g.y0)) + i * g.spacing - g.margin;
      const int y_lo = std::max(cy - R, 0), y_hi = std::min(cy + R, t.rows - 1);
      for (int j = 0; j < g.cols; ++j) {
        const int cx = static_cast<int>(std::floor(g.x0)) + j * g.spacing - g.margin;
        const int x_lo = std::max(cx - R, 0), x_hi = std::min(cx + R, t.cols - 1);
        double sum = 0;
        for (int y = y_lo; y <= y_hi; ++y) {
          const float* p = t.ptr<float>(y);
          const float* w = wx.data() + (R - cx);
          float row = 0;
          for (int x = x_lo; x <= x_hi; ++x) row += w[x] * p[x];
          sum += static_cast<double>(wy[static_cast<size_t>(y - cy + R)]) * row;
        }
        d.values[(static_cast<size_t>(l) * g.rows + i) * g.cols + j] = std::tanh(sum);
      }
    }
  }
  return d;
}

DenseDescriptor GaborGrid::computeDense(const cv::Mat& image) const {
  checkImageSize(image.size());
  return pool(competedResponses(normalisedInput(image)));
}

bool GaborGrid::isBlank(const DescriptorValue& value) const {
  const auto* d = std::get_if<DenseDescriptor>(&value);
  if (!d) return false;
  for (double v : d->values)
    if (v >= options_.blank_threshold) return false;
  return true;
}

std::vector<Stage> GaborGrid::stages(const cv::Mat& image) const {
  constexpr int kZoom = 6;
  const cv::Mat1f input = normalisedInput(image);
  const std::vector<cv::Mat1f> r = competedResponses(input);
  const DenseDescriptor d = pool(r);
  std::vector<Stage> out;
  // z-scores -3..3 over the byte range.
  out.push_back({"input, z-score -3..3", enlarge(toByte(input, -3.0, 3.0), kZoom)});
  double hi = 0;
  for (const auto& m : r) {
    double lo_m, hi_m;
    cv::minMaxLoc(m, &lo_m, &hi_m);
    hi = std::max(hi, hi_m);
  }
  const GridLayout& g = layout_;
  for (int l = 0; l < g.layers; ++l) {
    const int sc = l / options_.orientations, o = l % options_.orientations;
    const std::string label =
        (options_.scales > 1 ? "scale " + std::to_string(sc) + ", " : std::string()) + "edges at " +
        std::to_string(o * 180 / options_.orientations) + " deg";
    out.push_back({label + ": r after competition",
                   enlarge(toByte(r[static_cast<size_t>(l)], 0.0, std::max(hi, 1e-6)), kZoom)});
    cv::Mat1f cells(g.rows, g.cols);
    for (int i = 0; i < g.rows; ++i)
      for (int j = 0; j < g.cols; ++j)
        cells(i, j) =
            static_cast<float>(d.values[(static_cast<size_t>(l) * g.rows + i) * g.cols + j]);
    out.push_back({label + ": complex cells 0..1", enlarge(toByte(cells, 0.0, 1.0), 32)});
  }
  return out;
}

std::unique_ptr<Descriptor> createGaborGrid(const Json& options, const std::string& where) {
  return std::make_unique<GaborGrid>(optionsFromJson<GaborGridOptions>(options, where));
}

}  // namespace ratvision::descriptors
