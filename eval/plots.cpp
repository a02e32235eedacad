#include "eval/plots.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "common/file_io.h"

namespace ratvision::eval {
namespace {

const cv::Scalar kWhite(255, 255, 255);
const cv::Scalar kBlack(0, 0, 0);
const cv::Scalar kGridGrey(225, 225, 225);
const cv::Vec3b kNanGrey(128, 128, 128);
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kFontScale = 0.5;
constexpr int kMinMatrixSide = 400;  // small distance matrices are enlarged to about this
constexpr int kMatrixLeft = 70;
constexpr int kMatrixTop = 15;
constexpr int kMatrixRight = 130;  // room for the colour bar
constexpr int kMatrixBottom = 50;

// Tab10 in BGR: distinct colours for the first ten curves.
const cv::Scalar kPalette[] = {
    {180, 119, 31}, {14, 127, 255}, {44, 160, 44},   {40, 39, 214},  {189, 103, 148},
    {75, 86, 140},  {194, 119, 227}, {127, 127, 127}, {34, 189, 188}, {207, 190, 23}};

cv::Scalar curveColour(size_t i) {
  constexpr size_t kN = sizeof(kPalette) / sizeof(kPalette[0]);
  if (i < kN) return kPalette[i];
  // Beyond the palette: golden-angle hues, darker so they read on white.
  cv::Mat3b hsv(1, 1, cv::Vec3b(static_cast<uchar>((i * 137) % 180), 220, 180));
  cv::Mat3b bgr;
  cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
  return cv::Scalar(bgr(0, 0)[0], bgr(0, 0)[1], bgr(0, 0)[2]);
}

std::string formatTick(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", v);
  return buf;
}

// 1, 2 or 5 times a power of ten giving about `target` intervals over span.
double niceStep(double span, int target) {
  if (span <= 0) return 1.0;
  const double raw = span / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0}) {
    if (m * mag >= raw) return m * mag;
  }
  return 10.0 * mag;
}

void putTextCentered(cv::Mat3b& img, const std::string& text, cv::Point centre) {
  int baseline = 0;
  const cv::Size s = cv::getTextSize(text, kFont, kFontScale, 1, &baseline);
  cv::putText(img, text, {centre.x - s.width / 2, centre.y + s.height / 2}, kFont, kFontScale,
              kBlack, 1, cv::LINE_AA);
}

// Text rotated to read bottom to top, centred on `centre`.
void putTextVertical(cv::Mat3b& img, const std::string& text, cv::Point centre) {
  int baseline = 0;
  const cv::Size s = cv::getTextSize(text, kFont, kFontScale, 1, &baseline);
  cv::Mat3b strip(s.height + baseline + 4, s.width + 4, cv::Vec3b(255, 255, 255));
  cv::putText(strip, text, {2, s.height + 2}, kFont, kFontScale, kBlack, 1, cv::LINE_AA);
  cv::Mat3b rotated;
  cv::rotate(strip, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
  cv::Rect roi(centre.x - rotated.cols / 2, centre.y - rotated.rows / 2, rotated.cols,
               rotated.rows);
  roi &= cv::Rect(0, 0, img.cols, img.rows);
  rotated(cv::Rect(0, 0, roi.width, roi.height)).copyTo(img(roi));
}

// A data-to-pixel mapping with a framed plot area, grid, ticks and titles.
class Axes {
 public:
  Axes(cv::Mat3b& img, double x0, double x1, double y0, double y1)
      : img_(img), x0_(x0), x1_(x1 > x0 ? x1 : x0 + 1), y0_(y0), y1_(y1 > y0 ? y1 : y0 + 1) {
    area_ = cv::Rect(70, 20, img.cols - 70 - 20, img.rows - 20 - 55);
  }

  cv::Point toPixel(double x, double y) const {
    const double fx = (x - x0_) / (x1_ - x0_);
    const double fy = (y - y0_) / (y1_ - y0_);
    return {area_.x + static_cast<int>(std::lround(fx * (area_.width - 1))),
            area_.y + area_.height - 1 - static_cast<int>(std::lround(fy * (area_.height - 1)))};
  }

  void draw(double x_step, double y_step, const std::string& x_title,
            const std::string& y_title) {
    std::vector<std::pair<double, std::string>> x_ticks;
    for (double x = std::ceil(x0_ / x_step) * x_step; x <= x1_ + 1e-9 * x_step; x += x_step)
      x_ticks.emplace_back(x, formatTick(std::abs(x) < 1e-12 ? 0.0 : x));
    draw(x_ticks, y_step, x_title, y_title);
  }

  // As draw, with the x ticks given: (position, label).
  void draw(const std::vector<std::pair<double, std::string>>& x_ticks, double y_step,
            const std::string& x_title, const std::string& y_title) {
    for (const auto& [x, label] : x_ticks) {
      const cv::Point p = toPixel(x, y0_);
      cv::line(img_, {p.x, area_.y}, p, kGridGrey, 1);
      cv::line(img_, p, {p.x, p.y + 5}, kBlack, 1);
      putTextCentered(img_, label, {p.x, p.y + 15});
    }
    for (double y = std::ceil(y0_ / y_step) * y_step; y <= y1_ + 1e-9 * y_step; y += y_step) {
      const cv::Point p = toPixel(x0_, y);
      cv::line(img_, p, {area_.x + area_.width - 1, p.y}, kGridGrey, 1);
      cv::line(img_, {p.x - 5, p.y}, p, kBlack, 1);
      const std::string t = formatTick(std::abs(y) < 1e-12 ? 0.0 : y);
      int baseline = 0;
      const cv::Size s = cv::getTextSize(t, kFont, kFontScale, 1, &baseline);
      cv::putText(img_, t, {p.x - 8 - s.width, p.y + s.height / 2}, kFont, kFontScale, kBlack, 1,
                  cv::LINE_AA);
    }
    cv::rectangle(img_, area_, kBlack, 1);
    putTextCentered(img_, x_title, {area_.x + area_.width / 2, img_.rows - 15});
    putTextVertical(img_, y_title, {15, area_.y + area_.height / 2});
  }

  const cv::Rect& area() const { return area_; }

 private:
  cv::Mat3b& img_;
  double x0_, x1_, y0_, y1_;
  cv::Rect area_;
};

// A boxed legend of coloured entries at the given corner of the plot area.
void drawLegend(cv::Mat3b& img, const cv::Rect& area,
                const std::vector<std::pair<std::string, cv::Scalar>>& entries, bool bottom_left,
                bool markers) {
  if (entries.empty()) return;
  int text_w = 0;
  int baseline = 0;
  for (const auto& [text, colour] : entries) {
    text_w = std::max(text_w, cv::getTextSize(text, kFont, kFontScale, 1, &baseline).width);
  }
  const int line_h = 20;
  const cv::Size box(text_w + 45, static_cast<int>(entries.size()) * line_h + 10);
  const cv::Point origin = bottom_left
                               ? cv::Point(area.x + 10, area.y + area.height - 10 - box.height)
                               : cv::Point(area.x + 10, area.y + 10);
  const cv::Rect r(origin, box);
  cv::rectangle(img, r, kWhite, cv::FILLED);
  cv::rectangle(img, r, kBlack, 1);
  for (size_t i = 0; i < entries.size(); ++i) {
    const int y = origin.y + 5 + static_cast<int>(i) * line_h + line_h / 2;
    if (markers) {
      cv::circle(img, {origin.x + 18, y}, 4, entries[i].second, cv::FILLED, cv::LINE_AA);
    } else {
      cv::line(img, {origin.x + 6, y}, {origin.x + 30, y}, entries[i].second, 2, cv::LINE_AA);
    }
    cv::putText(img, entries[i].first, {origin.x + 38, y + 5}, kFont, kFontScale, kBlack, 1,
                cv::LINE_AA);
  }
}

void checkSize(const PlotSize& size, const char* what) {
  if (size.width < 200 || size.height < 150) {
    throwConfig(std::string(what) + ": plot size " + std::to_string(size.width) + "x" +
                std::to_string(size.height) + " is below the minimum 200x150");
  }
}

}  // namespace

cv::Mat3b renderPrCurves(const std::vector<Curve>& curves, const PlotSize& size) {
  checkSize(size, "pr plot");
  cv::Mat3b img(size.height, size.width, cv::Vec3b(255, 255, 255));
  Axes axes(img, 0.0, 1.0, 0.0, 1.0);
  axes.draw(0.1, 0.1, "recall", "precision");
  std::vector<std::pair<std::string, cv::Scalar>> legend;
  for (size_t c = 0; c < curves.size(); ++c) {
    const Curve& curve = curves[c];
    const cv::Scalar colour = curveColour(c);
    if (!curve.points.empty()) {
      std::vector<cv::Point> poly{axes.toPixel(0.0, curve.points.front().precision)};
      for (const PrPoint& p : curve.points) poly.push_back(axes.toPixel(p.recall, p.precision));
      cv::polylines(img, poly, false, colour, 2, cv::LINE_AA);
    }
    char auc[32];
    std::snprintf(auc, sizeof(auc), " (AUC %.3f)", curve.auc);
    legend.emplace_back(curve.label + auc, colour);
  }
  drawLegend(img, axes.area(), legend, true, false);
  return img;
}

cv::Mat3b renderRecallAtN(const std::vector<RecallCurve>& curves, const PlotSize& size) {
  checkSize(size, "recall@N plot");
  cv::Mat3b img(size.height, size.width, cv::Vec3b(255, 255, 255));
  Axes axes(img, 1.0, static_cast<double>(kMaxRankN), 0.0, 1.0);
  axes.draw(niceStep(kMaxRankN - 1, 8), 0.1, "N (matches per query)", "recall@N");
  const auto line = [&](const std::vector<double>& values, const cv::Scalar& colour, int thickness) {
    std::vector<cv::Point> poly;
    for (size_t n = 0; n < values.size() && std::isfinite(values[n]); ++n) {
      poly.push_back(axes.toPixel(static_cast<double>(n + 1), values[n]));
    }
    cv::polylines(img, poly, false, colour, thickness, cv::LINE_AA);
  };
  std::vector<std::pair<std::string, cv::Scalar>> legend;
  for (size_t c = 0; c < curves.size(); ++c) {
    line(curves[c].recall, curveColour(c), 2);
    legend.emplace_back(curves[c].label, curveColour(c));
  }
  if (!curves.empty()) {
    const cv::Scalar grey(150, 150, 150);
    line(curves.front().chance, grey, 1);
    legend.emplace_back("chance (random ranking)", grey);
  }
  drawLegend(img, axes.area(), legend, false, false);
  return img;
}

cv::Mat3b renderTemplates(const std::vector<matching::LearningEvent>& events,
                          const PlotSize& size) {
  checkSize(size, "templates plot");
  cv::Mat3b img(size.height, size.width, cv::Vec3b(255, 255, 255));
  uint32_t max_frame = 0;
  uint32_t max_id = 0;
  bool any_blank = false;
  for (const auto& e : events) {
    max_frame = std::max(max_frame, e.frame);
    if (e.blank()) {
      any_blank = true;
    } else {
      max_id = std::max(max_id, e.template_id);
    }
  }
  Axes axes(img, 0.0, max_frame, 0.0, max_id);
  axes.draw(niceStep(max_frame, 8), niceStep(max_id, 6), "frame", "template");
  const cv::Scalar kNewColour = kPalette[1];      // orange
  const cv::Scalar kMatchedColour = kPalette[0];  // blue
  const cv::Scalar kBlankColour(128, 128, 128);    // grey, drawn on the frame axis
  const int radius = events.size() > 2000 ? 1 : 2;
  for (const auto& e : events) {
    if (e.blank()) cv::circle(img, axes.toPixel(e.frame, 0), radius, kBlankColour, cv::FILLED);
  }
  // Matches on top: they are the loop closures a reader looks for.
  for (bool pass_new : {true, false}) {
    for (const auto& e : events) {
      if (e.blank() || e.is_new != pass_new) continue;
      cv::circle(img, axes.toPixel(e.frame, e.template_id), radius,
                 pass_new ? kNewColour : kMatchedColour, cv::FILLED);
    }
  }
  std::vector<std::pair<std::string, cv::Scalar>> legend = {{"new template", kNewColour},
                                                            {"matched", kMatchedColour}};
  if (any_blank) legend.push_back({"blank (no visual input)", kBlankColour});
  drawLegend(img, axes.area(), legend, false, true);
  return img;
}

cv::Mat3b renderExperienceMap(const std::vector<slam::Experience>& experiences, const std::vector<slam::Link>& links,
                              const std::vector<cv::Point2d>& truth, const PlotSize& size) {
  checkSize(size, "map plot");
  cv::Mat3b img(size.height, size.width, cv::Vec3b(255, 255, 255));
  double x0 = 0, x1 = 0, y0 = 0, y1 = 0;
  bool first = true;
  auto extend = [&](double x, double y) {
    if (!std::isfinite(x) || !std::isfinite(y)) return;
    if (first) {
      x0 = x1 = x;
      y0 = y1 = y;
      first = false;
    }
    x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
  };
  for (const auto& e : experiences) extend(e.map.x, e.map.y);
  for (const auto& p : truth) extend(p.x, p.y);
  // One scale on both axes: widen the narrower range around its centre.
  const cv::Rect area(70, 20, size.width - 90, size.height - 75);
  const double span = std::max({(x1 - x0) / area.width, (y1 - y0) / area.height, 1e-9}) * 1.05;
  const double cx = (x0 + x1) / 2, cy = (y0 + y1) / 2;
  x0 = cx - span * area.width / 2, x1 = cx + span * area.width / 2;
  y0 = cy - span * area.height / 2, y1 = cy + span * area.height / 2;
  Axes axes(img, x0, x1, y0, y1);
  axes.draw(niceStep(x1 - x0, 8), niceStep(y1 - y0, 6), "x (m)", "y (m)");
  const cv::Scalar kTruthColour(170, 170, 170);
  const cv::Scalar kLinkColour = kPalette[0];
  const cv::Scalar kLoopColour = kPalette[3];
  auto px = [&](double x, double y) { return axes.toPixel(x, y); };
  for (size_t i = 1; i < truth.size(); ++i)
    cv::line(img, px(truth[i - 1].x, truth[i - 1].y), px(truth[i].x, truth[i].y), kTruthColour, 1, cv::LINE_AA);
  for (bool loops : {false, true}) {
    for (const auto& l : links) {
      if (l.loop_closure != loops) continue;
      const auto& a = experiences[l.from].map;
      const auto& b = experiences[l.to].map;
      cv::line(img, px(a.x, a.y), px(b.x, b.y), loops ? kLoopColour : kLinkColour, loops ? 2 : 1, cv::LINE_AA);
    }
  }
  for (const auto& e : experiences) cv::circle(img, px(e.map.x, e.map.y), 1, kLinkColour, cv::FILLED);
  std::vector<std::pair<std::string, cv::Scalar>> legend = {{"experience map", kLinkColour},
                                                            {"loop-closure link", kLoopColour}};
  if (!truth.empty()) legend.push_back({"ground truth (aligned)", kTruthColour});
  drawLegend(img, axes.area(), legend, false, true);
  return img;
}

cv::Mat1f blockMin(const cv::Mat1f& m, int block) {
  if (block < 1) throwConfig("blockMin: block " + std::to_string(block) + " < 1");
  const int rows = (m.rows + block - 1) / block;
  const int cols = (m.cols + block - 1) / block;
  cv::Mat1f out(rows, cols, std::numeric_limits<float>::quiet_NaN());
  for (int r = 0; r < m.rows; ++r) {
    const float* row = m[r];
    float* dst = out[r / block];
    for (int c = 0; c < m.cols; ++c) {
      float& d = dst[c / block];
      if (!std::isnan(row[c]) && (std::isnan(d) || row[c] < d)) d = row[c];
    }
  }
  return out;
}

cv::Rect distanceMatrixRect(int rows, int cols, int max_side) {
  if (max_side < 1) throwConfig("distance plot: max_side " + std::to_string(max_side) + " < 1");
  if (rows < 1 || cols < 1) throwInput("distance plot: empty distance matrix");
  const int side = std::max(rows, cols);
  int w = cols;
  int h = rows;
  if (side > max_side) {
    const int block = (side + max_side - 1) / max_side;
    w = (cols + block - 1) / block;
    h = (rows + block - 1) / block;
  } else {
    const int scale = std::max(1, kMinMatrixSide / side);
    w *= scale;
    h *= scale;
  }
  return {kMatrixLeft, kMatrixTop, w, h};
}

cv::Mat3b renderDistanceMatrix(const cv::Mat1f& distances, int max_side) {
  const cv::Rect rect = distanceMatrixRect(distances.rows, distances.cols, max_side);
  const int side = std::max(distances.rows, distances.cols);
  const cv::Mat1f small =
      side > max_side ? blockMin(distances, (side + max_side - 1) / max_side) : distances;

  float lo = std::numeric_limits<float>::infinity();
  float hi = -std::numeric_limits<float>::infinity();
  for (float v : small) {
    if (std::isfinite(v)) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }
  const bool any_finite = lo <= hi;
  cv::Mat1b levels(small.size(), 0);
  for (int r = 0; r < small.rows; ++r) {
    for (int c = 0; c < small.cols; ++c) {
      const float v = small(r, c);
      if (std::isnan(v) || !any_finite) continue;
      const double f = (hi > lo && std::isfinite(v)) ? (v - lo) / (hi - lo) : (v > lo ? 1.0 : 0.0);
      levels(r, c) = cv::saturate_cast<uchar>(f * 255.0);
    }
  }
  cv::Mat3b colours;
  cv::applyColorMap(levels, colours, cv::COLORMAP_VIRIDIS);
  for (int r = 0; r < small.rows; ++r) {
    for (int c = 0; c < small.cols; ++c) {
      if (std::isnan(small(r, c))) colours(r, c) = kNanGrey;
    }
  }

  cv::Mat3b img(rect.y + rect.height + kMatrixBottom, rect.x + rect.width + kMatrixRight,
                cv::Vec3b(255, 255, 255));
  cv::resize(colours, img(rect), rect.size(), 0, 0, cv::INTER_NEAREST);
  cv::rectangle(img, {rect.x - 1, rect.y - 1, rect.width + 2, rect.height + 2}, kBlack, 1);

  // Ticks in original indices: refs along the bottom, queries down the left.
  const int bottom = rect.y + rect.height;
  const double x_step = niceStep(distances.cols, 5);
  for (double x = 0; x <= distances.cols; x += x_step) {
    const int px = rect.x + static_cast<int>(x / distances.cols * rect.width);
    cv::line(img, {px, bottom}, {px, bottom + 5}, kBlack, 1);
    putTextCentered(img, formatTick(x), {px, bottom + 15});
  }
  const double y_step = niceStep(distances.rows, 5);
  for (double y = 0; y <= distances.rows; y += y_step) {
    const int py = rect.y + static_cast<int>(y / distances.rows * rect.height);
    cv::line(img, {rect.x - 6, py}, {rect.x - 1, py}, kBlack, 1);
    const std::string t = formatTick(y);
    int baseline = 0;
    const cv::Size s = cv::getTextSize(t, kFont, kFontScale, 1, &baseline);
    cv::putText(img, t, {rect.x - 9 - s.width, py + s.height / 2}, kFont, kFontScale, kBlack, 1,
                cv::LINE_AA);
  }
  putTextCentered(img, "ref", {rect.x + rect.width / 2, img.rows - 12});
  putTextVertical(img, "query", {12, rect.y + rect.height / 2});

  // Colour bar: bright (far) at the top.
  const cv::Rect bar(rect.x + rect.width + 15, rect.y, 18, rect.height);
  cv::Mat1b ramp(bar.height, 1);
  for (int r = 0; r < bar.height; ++r) {
    const double f = static_cast<double>(bar.height - 1 - r) / std::max(1, bar.height - 1);
    ramp(r, 0) = cv::saturate_cast<uchar>(255.0 * f);
  }
  cv::Mat3b ramp_bgr;
  cv::applyColorMap(ramp, ramp_bgr, cv::COLORMAP_VIRIDIS);
  cv::resize(ramp_bgr, img(bar), bar.size(), 0, 0, cv::INTER_NEAREST);
  cv::rectangle(img, bar, kBlack, 1);
  if (any_finite) {
    char text[32];
    std::snprintf(text, sizeof(text), "%.4g", hi);
    cv::putText(img, text, {bar.x + bar.width + 4, bar.y + 10}, kFont, 0.4, kBlack, 1, cv::LINE_AA);
    std::snprintf(text, sizeof(text), "%.4g", lo);
    cv::putText(img, text, {bar.x + bar.width + 4, bar.y + bar.height}, kFont, 0.4, kBlack, 1,
                cv::LINE_AA);
  }
  putTextVertical(img, "distance", {bar.x + bar.width + 30, bar.y + bar.height / 2});
  return img;
}

namespace {

// A search-space value as a tick label.
std::string valueLabel(const Json& v) {
  if (v.is_number()) return formatTick(v.get<double>());
  return v.is_string() ? v.get<std::string>() : v.dump();
}

// The index of a trial's value in dimension d, or -1.
int valueIndex(const SearchDimension& dim, const Json& trial) {
  const Json& params = trial.at("params");
  const auto it = params.find(dim.key);
  if (it == params.end()) return -1;
  for (size_t k = 0; k < dim.values.size(); ++k) {
    if (dim.values[k] == *it) return static_cast<int>(k);
  }
  return -1;
}

// The trial's metric, NaN when it has none.
double metricOf(const Json& trial, const std::string& metric) {
  const Json& m = trial.at("metrics");
  const auto it = m.find(metric);
  return it != m.end() && it->is_number() ? it->get<double>() : std::numeric_limits<double>::quiet_NaN();
}

// Every k-th label so that at most `room` / 60 px labels show.
std::vector<std::pair<double, std::string>> valueTicks(const SearchDimension& dim, int room) {
  const size_t n = dim.values.size();
  const size_t most = std::max<size_t>(1, static_cast<size_t>(room / 60));
  const size_t every = (n + most - 1) / most;
  std::vector<std::pair<double, std::string>> ticks;
  for (size_t k = 0; k < n; k += every) ticks.emplace_back(static_cast<double>(k), valueLabel(dim.values[k]));
  return ticks;
}

constexpr int kHeatLeft = 110, kHeatTop = 40, kHeatRight = 120, kHeatBottom = 60;

cv::Mat3b renderTuneHeatMap(const std::vector<SearchDimension>& dims, const std::vector<Json>& trials,
                            const std::string& metric, const PlotSize& size) {
  const int rows = static_cast<int>(dims[0].values.size()), cols = static_cast<int>(dims[1].values.size());
  cv::Mat1d grid(rows, cols, std::numeric_limits<double>::quiet_NaN());
  for (const Json& t : trials) {
    const int r = valueIndex(dims[0], t), c = valueIndex(dims[1], t);
    const double v = metricOf(t, metric);
    if (r >= 0 && c >= 0 && !std::isnan(v)) grid(r, c) = std::isnan(grid(r, c)) ? v : std::max(grid(r, c), v);
  }
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  cv::Point best(-1, -1);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const double v = grid(r, c);
      if (std::isnan(v)) continue;
      lo = std::min(lo, v);
      if (v > hi) hi = v, best = {c, r};
    }
  }
  cv::Mat3b img(size.height, size.width, cv::Vec3b(255, 255, 255));
  cv::Mat1b levels(1, 256);
  for (int i = 0; i < 256; ++i) levels(0, i) = static_cast<uchar>(i);
  cv::Mat3b viridis;
  cv::applyColorMap(levels, viridis, cv::COLORMAP_VIRIDIS);
  auto level = [&](double v) { return hi > lo ? static_cast<int>(std::lround((v - lo) / (hi - lo) * 255.0)) : 255; };
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const cv::Rect cell = tuneHeatMapCell(size, rows, cols, r, c);
      const double v = grid(r, c);
      const cv::Vec3b colour = std::isnan(v) ? kNanGrey : viridis(0, level(v));
      cv::rectangle(img, cell, cv::Scalar(colour[0], colour[1], colour[2]), cv::FILLED);
      if (!std::isnan(v) && cell.width >= 48 && cell.height >= 18) {
        char text[32];
        std::snprintf(text, sizeof text, "%.3f", v);
        int baseline = 0;
        const cv::Size s = cv::getTextSize(text, kFont, 0.4, 1, &baseline);
        cv::putText(img, text, {cell.x + (cell.width - s.width) / 2, cell.y + (cell.height + s.height) / 2}, kFont, 0.4,
                    level(v) < 128 ? kWhite : kBlack, 1, cv::LINE_AA);
      }
    }
  }
  const cv::Rect first = tuneHeatMapCell(size, rows, cols, 0, 0);
  const cv::Rect last = tuneHeatMapCell(size, rows, cols, rows - 1, cols - 1);
  const cv::Rect area(first.tl(), last.br());
  cv::rectangle(img, {area.x - 1, area.y - 1, area.width + 2, area.height + 2}, kBlack, 1);
  if (best.x >= 0) cv::rectangle(img, tuneHeatMapCell(size, rows, cols, best.y, best.x), cv::Scalar(0, 0, 255), 2);
  for (const auto& [k, label] : valueTicks(dims[1], area.width)) {
    const cv::Rect cell = tuneHeatMapCell(size, rows, cols, 0, static_cast<int>(k));
    putTextCentered(img, label, {cell.x + cell.width / 2, area.y + area.height + 15});
  }
  for (const auto& [k, label] : valueTicks(dims[0], area.height * 3)) {
    const cv::Rect cell = tuneHeatMapCell(size, rows, cols, static_cast<int>(k), 0);
    int baseline = 0;
    const cv::Size s = cv::getTextSize(label, kFont, kFontScale, 1, &baseline);
    cv::putText(img, label, {area.x - 8 - s.width, cell.y + (cell.height + s.height) / 2}, kFont, kFontScale, kBlack, 1,
                cv::LINE_AA);
  }
  putTextCentered(img, dims[1].key, {area.x + area.width / 2, img.rows - 20});
  putTextVertical(img, dims[0].key, {15, area.y + area.height / 2});
  putTextCentered(img, metric + " (best framed)", {area.x + area.width / 2, 20});
  // Colour bar: the highest metric at the top.
  const cv::Rect bar(area.x + area.width + 15, area.y, 18, area.height);
  for (int y = 0; y < bar.height; ++y) {
    const int l = bar.height > 1 ? 255 - y * 255 / (bar.height - 1) : 255;
    const cv::Vec3b c = viridis(0, l);
    cv::line(img, {bar.x, bar.y + y}, {bar.x + bar.width - 1, bar.y + y}, cv::Scalar(c[0], c[1], c[2]), 1);
  }
  cv::rectangle(img, bar, kBlack, 1);
  if (hi >= lo) {
    char text[32];
    std::snprintf(text, sizeof text, "%.4g", hi);
    cv::putText(img, text, {bar.x + bar.width + 4, bar.y + 10}, kFont, 0.4, kBlack, 1, cv::LINE_AA);
    std::snprintf(text, sizeof text, "%.4g", lo);
    cv::putText(img, text, {bar.x + bar.width + 4, bar.y + bar.height}, kFont, 0.4, kBlack, 1, cv::LINE_AA);
  }
  return img;
}

cv::Mat3b renderTunePanel(const std::vector<SearchDimension>& dims, const std::vector<Json>& trials,
                          const std::string& metric, size_t d, const PlotSize& size) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Json& t : trials) {
    const double v = metricOf(t, metric);
    if (!std::isnan(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  }
  if (!(hi >= lo)) lo = 0, hi = 1;
  const double pad = hi > lo ? 0.05 * (hi - lo) : 0.05;
  cv::Mat3b img(size.height, size.width, cv::Vec3b(255, 255, 255));
  const double n = static_cast<double>(dims[d].values.size());
  Axes axes(img, -0.5, n - 0.5, lo - pad, hi + pad);
  axes.draw(valueTicks(dims[d], axes.area().width), niceStep(hi - lo + 2 * pad, 6), dims[d].key, metric);
  const cv::Scalar kTrialGrey(160, 160, 160);
  for (const Json& t : trials) {
    const int k = valueIndex(dims[d], t);
    const double v = metricOf(t, metric);
    if (k >= 0 && !std::isnan(v)) cv::circle(img, axes.toPixel(k, v), 3, kTrialGrey, cv::FILLED, cv::LINE_AA);
  }
  const std::vector<double> best = bestPerValue(dims, trials, metric, d);
  std::vector<cv::Point> line;
  for (size_t k = 0; k < best.size(); ++k) {
    if (std::isnan(best[k])) continue;
    line.push_back(axes.toPixel(static_cast<double>(k), best[k]));
  }
  cv::polylines(img, line, false, kPalette[0], 2, cv::LINE_AA);
  for (const cv::Point& p : line) cv::circle(img, p, 4, kPalette[0], cv::FILLED, cv::LINE_AA);
  drawLegend(img, axes.area(), {{"best at this value", kPalette[0]}, {"a trial", kTrialGrey}}, true, true);
  return img;
}

}  // namespace

std::vector<double> bestPerValue(const std::vector<SearchDimension>& dims, const std::vector<Json>& trials,
                                 const std::string& metric, size_t d) {
  std::vector<double> best(dims.at(d).values.size(), std::numeric_limits<double>::quiet_NaN());
  for (const Json& t : trials) {
    const int k = valueIndex(dims[d], t);
    const double v = metricOf(t, metric);
    if (k < 0 || std::isnan(v)) continue;
    if (std::isnan(best[k]) || v > best[k]) best[k] = v;
  }
  return best;
}

cv::Rect tuneHeatMapCell(const PlotSize& size, int rows, int cols, int r, int c) {
  const int w = std::max(1, (size.width - kHeatLeft - kHeatRight) / std::max(1, cols));
  const int h = std::max(1, (size.height - kHeatTop - kHeatBottom) / std::max(1, rows));
  return {kHeatLeft + c * w, kHeatTop + r * h, w, h};
}

cv::Mat3b renderTunePlot(const std::vector<SearchDimension>& dims, const std::vector<Json>& trials,
                         const std::string& metric, const PlotSize& size) {
  checkSize(size, "tune plot");
  if (dims.empty()) throwConfig("tune plot: a search space without a dimension");
  if (dims.size() == 2) return renderTuneHeatMap(dims, trials, metric, size);
  std::vector<cv::Mat> panels;
  for (size_t d = 0; d < dims.size(); ++d) panels.push_back(renderTunePanel(dims, trials, metric, d, size));
  cv::Mat3b img;
  cv::vconcat(panels, img);
  return img;
}

void writePng(const cv::Mat& image, const std::filesystem::path& path) {
  std::vector<uchar> png;
  bool ok = false;
  try {
    ok = cv::imencode(".png", image, png);
  } catch (const cv::Exception& e) {
    throwOutput(path.string() + ": cannot encode PNG: " + e.what());
  }
  if (!ok) throwOutput(path.string() + ": cannot encode PNG");
  writeFileAtomic(path, std::string(png.begin(), png.end()));
}

cv::Mat3b renderStages(const std::vector<descriptors::Stage>& stages) {
  constexpr int kBoxW = 400, kBoxH = 300, kLabelH = 28, kPad = 10, kPerRow = 2;
  const int n = static_cast<int>(stages.size());
  const int rows = std::max(1, (n + kPerRow - 1) / kPerRow);
  const int panel_w = kBoxW + 2 * kPad, panel_h = kBoxH + kLabelH + 2 * kPad;
  cv::Mat3b img(rows * panel_h, std::min(n, kPerRow) * panel_w + (n == 0 ? panel_w : 0),
                cv::Vec3b(255, 255, 255));
  for (int i = 0; i < n; ++i) {
    cv::Mat src = stages[i].image;
    CV_Assert(!src.empty() && src.depth() == CV_8U);
    cv::Mat bgr;
    if (src.channels() == 1) {
      cv::cvtColor(src, bgr, cv::COLOR_GRAY2BGR);
    } else {
      bgr = src;
    }
    const double scale = std::min(static_cast<double>(kBoxW) / bgr.cols, static_cast<double>(kBoxH) / bgr.rows);
    cv::Mat scaled;
    cv::resize(bgr, scaled, cv::Size(std::max(1, static_cast<int>(bgr.cols * scale)),
                                     std::max(1, static_cast<int>(bgr.rows * scale))),
               0, 0, scale > 1 ? cv::INTER_NEAREST : cv::INTER_AREA);
    const int x0 = (i % kPerRow) * panel_w + kPad, y0 = (i / kPerRow) * panel_h + kPad;
    cv::putText(img, stages[i].name, cv::Point(x0, y0 + 18), cv::FONT_HERSHEY_SIMPLEX, 0.55,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    scaled.copyTo(img(cv::Rect(x0, y0 + kLabelH, scaled.cols, scaled.rows)));
  }
  return img;
}

}  // namespace ratvision::eval
