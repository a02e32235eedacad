#include "eval/plots.h"

#include <cmath>
#include <filesystem>
#include <limits>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "matching/match.h"

namespace ratvision::eval {
namespace {

namespace fs = std::filesystem;
using matching::LearningEvent;

const float kNan = std::numeric_limits<float>::quiet_NaN();

// Where the PNGs land so a person can look at them.
fs::path outDir() {
  const fs::path dir = fs::path(RATVISION_BINARY_DIR) / "test_out" / "eval_plots";
  fs::create_directories(dir);
  return dir;
}

size_t countColour(const cv::Mat3b& img, cv::Vec3b colour) {
  size_t n = 0;
  for (const cv::Vec3b& p : img) n += p == colour;
  return n;
}

bool nonConstant(const cv::Mat3b& img) {
  double lo = 0, hi = 0;
  cv::minMaxLoc(img.reshape(1), &lo, &hi);
  return hi > lo;
}

std::vector<PrPoint> syntheticCurve(double quality) {
  std::vector<PrPoint> pts;
  for (int i = 1; i <= 50; ++i) {
    const double r = i / 50.0;
    pts.push_back({double(i), std::max(0.0, 1.0 - std::pow(r, quality)), r});
  }
  return pts;
}

TEST(Plots, PrCurvesHaveSizeAndOneColourPerCurve) {
  std::vector<Curve> curves;
  for (double q : {0.5, 1.0, 2.0, 4.0}) {
    curves.push_back({"run q=" + std::to_string(q).substr(0, 3), syntheticCurve(q), 0.0});
    curves.back().auc = prAuc(curves.back().points);
  }
  const cv::Mat3b img = renderPrCurves(curves, {640, 480});
  EXPECT_EQ(img.cols, 640);
  EXPECT_EQ(img.rows, 480);
  EXPECT_TRUE(nonConstant(img));
  // The first two palette colours (tab10 blue, orange) are drawn.
  EXPECT_GT(countColour(img, {180, 119, 31}), 100u);
  EXPECT_GT(countColour(img, {14, 127, 255}), 100u);
  writePng(img, outDir() / "pr.png");
  const cv::Mat back = cv::imread((outDir() / "pr.png").string());
  EXPECT_EQ(back.size(), img.size());
}

TEST(Plots, TemplatesShowNewAndMatchedFrames) {
  std::vector<LearningEvent> events;
  uint32_t next = 0;
  for (uint32_t t = 0; t < 600; ++t) {
    const bool revisit = t >= 400 && t < 550;
    const uint32_t id = revisit ? (t - 400) / 2 : next;
    events.push_back({t, id, !revisit, t == 0 ? INFINITY : 0.1});
    if (!revisit) ++next;
  }
  const cv::Mat3b img = renderTemplates(events);
  EXPECT_EQ(img.cols, 800);
  EXPECT_EQ(img.rows, 600);
  EXPECT_GT(countColour(img, {14, 127, 255}), 200u);  // new: orange
  EXPECT_GT(countColour(img, {180, 119, 31}), 200u);  // matched: blue
  writePng(img, outDir() / "templates.png");
}

TEST(Plots, BlockMinSkipsNan) {
  cv::Mat1f m = (cv::Mat1f(3, 5) << 5, 4, kNan, kNan, 9,  //
                 3, 8, kNan, kNan, 1,                       //
                 7, kNan, 2, 6, kNan);
  const cv::Mat1f b = blockMin(m, 2);
  ASSERT_EQ(b.rows, 2);
  ASSERT_EQ(b.cols, 3);
  EXPECT_EQ(b(0, 0), 3);
  EXPECT_TRUE(std::isnan(b(0, 1)));
  EXPECT_EQ(b(0, 2), 1);
  EXPECT_EQ(b(1, 0), 7);
  EXPECT_EQ(b(1, 1), 2);
  EXPECT_TRUE(std::isnan(b(1, 2)));
  EXPECT_THROW(blockMin(m, 0), Error);
}

TEST(Plots, DistanceMatrixGreyWhereNotEligible) {
  // One sequence: ref r eligible for query q when r < q - 5.
  const int n = 120;
  cv::Mat1f d(n, n, kNan);
  for (int q = 0; q < n; ++q) {
    for (int r = 0; r + 5 < q; ++r) d(q, r) = std::abs(std::sin(0.05 * (q - r))) + 0.01f * r;
  }
  const cv::Rect rect = distanceMatrixRect(n, n);
  EXPECT_EQ(rect.width, 360);  // enlarged by 3
  EXPECT_EQ(rect.height, 360);
  const cv::Mat3b img = renderDistanceMatrix(d);
  EXPECT_GE(img.cols, rect.x + rect.width);
  EXPECT_GE(img.rows, rect.y + rect.height);
  EXPECT_EQ(img(rect.y + 10, rect.x + rect.width - 10), cv::Vec3b(128, 128, 128));  // upper right
  EXPECT_NE(img(rect.y + rect.height - 10, rect.x + 10), cv::Vec3b(128, 128, 128));
  EXPECT_TRUE(nonConstant(img(rect)));
  writePng(img, outDir() / "distance.png");
}

TEST(Plots, LargeDistanceMatrixIsBlockMinDownsampled) {
  const cv::Rect rect = distanceMatrixRect(3000, 2500, 1000);
  EXPECT_EQ(rect.height, 1000);
  EXPECT_EQ(rect.width, 834);  // block 3
  cv::Mat1f d(3000, 2500);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(1.0f, 2.0f);
  for (float& v : d) v = u(rng);
  d(1500, 1200) = 0.0f;  // a single minimum survives the block-min
  const cv::Mat3b img = renderDistanceMatrix(d, 1000);
  EXPECT_GT(img.rows, rect.y + rect.height);
  EXPECT_GT(img.cols, rect.x + rect.width);
  const cv::Vec3b darkest = img(rect.y + 500, rect.x + 400);
  EXPECT_LT(int(darkest[0]) + darkest[1] + darkest[2], 200);  // viridis' dark end
  EXPECT_THROW(renderDistanceMatrix(cv::Mat1f(), 1000), Error);
}

TEST(Plots, WritePngFailureIsAnOutputError) {
  try {
    writePng(cv::Mat3b(10, 10), outDir() / "missing" / "x.png");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kOutput);
  }
}

TEST(Plots, PrCurveStartsAtRecallZeroWithItsFirstPrecision) {
  // One point (recall 0.5, precision 0.55): a flat segment from (0, 0.55).
  // Plot area of 640x480: x 70..619, y 20..424, so precision 0.55 is row
  // 20 + 404 - round(0.55 * 404) = 202 and recall 0.5 column 70 + round(274.5) = 345.
  const cv::Mat3b img = renderPrCurves({{"one", {{1.0, 0.55, 0.5}}, 0.275}}, {640, 480});
  const cv::Vec3b blue(180, 119, 31);
  for (int x : {100, 150, 210, 300}) EXPECT_EQ(img(202, x), blue) << x;
  // Nothing is drawn from (0, 1) in the top left corner.
  EXPECT_EQ(countColour(img(cv::Rect(72, 22, 100, 100)), blue), 0u);
}

cv::Vec3b viridis(int level) {
  cv::Mat1b l(1, 1, static_cast<uchar>(level));
  cv::Mat3b c;
  cv::applyColorMap(l, c, cv::COLORMAP_VIRIDIS);
  return c(0, 0);
}

TEST(Plots, DistanceMatrixCellsHaveTheirLevelRowsAreQueriesColumnsRefs) {
  // Finite min 0, max 5; level 255 (v - 0) / 5: 0 -> 0, 1 -> 51, 3 -> 153,
  // 5 -> 255, +inf -> 255 (bright); NaN grey.
  const cv::Mat1f d = (cv::Mat1f(2, 3) << 0, 1, 5, kNan, 3, INFINITY);
  const cv::Rect rect = distanceMatrixRect(2, 3);
  ASSERT_EQ(rect.width, 399);  // 3 columns enlarged by 400 / 3 = 133
  ASSERT_EQ(rect.height, 266);
  const cv::Mat3b img = renderDistanceMatrix(d);
  auto cell = [&](int r, int c) { return img(rect.y + r * 133 + 66, rect.x + c * 133 + 66); };
  EXPECT_EQ(cell(0, 0), viridis(0));
  EXPECT_EQ(cell(0, 1), viridis(51));
  EXPECT_EQ(cell(0, 2), viridis(255));
  EXPECT_EQ(cell(1, 0), cv::Vec3b(128, 128, 128));
  EXPECT_EQ(cell(1, 1), viridis(153));
  EXPECT_EQ(cell(1, 2), viridis(255));
}

TEST(Plots, TemplatesDrawEachFrameAtItsTemplateInItsStatusColour) {
  // f0 new T0, f1 new T1, f2 matches T0, f3 blank, f4 new T2. Axes frames
  // 0..4, templates 0..2 over the area x 70..779, y 20..544 of 800x600:
  // pixel (70 + round(f / 4 * 709), 544 - round(id / 2 * 524)).
  const std::vector<LearningEvent> events = {{0, 0, true, INFINITY},
                                             {1, 1, true, 0.5},
                                             {2, 0, false, 0.1},
                                             {3, matching::kBlankTemplate, false, INFINITY},
                                             {4, 2, true, 0.5}};
  const cv::Mat3b img = renderTemplates(events);
  const cv::Vec3b orange(14, 127, 255), blue(180, 119, 31), grey(128, 128, 128);
  EXPECT_EQ(img(544, 70), orange);   // f0 T0
  EXPECT_EQ(img(282, 247), orange);  // f1 T1: 70 + 177, 544 - 262
  EXPECT_EQ(img(544, 425), blue);    // f2 T0: 70 + round(354.5)
  EXPECT_EQ(img(544, 602), grey);    // f3 on the frame axis: 70 + 532
  EXPECT_EQ(img(20, 779), orange);   // f4 T2
}

// Trial-log lines as `ratvision tune` writes them (the parts the plot reads).
Json tuneTrial(double threshold, int shift, Json auc) {
  return {{"params", {{"vt_match_threshold", threshold}, {"vt_shift_match", shift}}}, {"metrics", {{"auc", auc}}}};
}

TEST(Plots, BestPerValueIsTheHighestMetricOfTheTrialsAtThatValue) {
  const std::vector<SearchDimension> dims = {{"vt_match_threshold", {0.1, 0.2}}, {"vt_shift_match", {1, 2, 3, 4}}};
  const std::vector<Json> trials = {tuneTrial(0.1, 2, 0.7), tuneTrial(0.1, 1, 0.5), tuneTrial(0.2, 1, 0.6),
                                    tuneTrial(0.2, 2, nullptr), tuneTrial(0.3, 3, 0.9)};  // 0.3: not a threshold of the space
  const std::vector<double> by_threshold = bestPerValue(dims, trials, "auc", 0);
  ASSERT_EQ(by_threshold.size(), 2u);
  EXPECT_EQ(by_threshold[0], 0.7);
  EXPECT_EQ(by_threshold[1], 0.6);
  const std::vector<double> by_shift = bestPerValue(dims, trials, "auc", 1);
  ASSERT_EQ(by_shift.size(), 4u);
  EXPECT_EQ(by_shift[0], 0.6);
  EXPECT_EQ(by_shift[1], 0.7);  // the null metric at shift 2 is not a value
  EXPECT_EQ(by_shift[2], 0.9);  // only its threshold is outside the space
  EXPECT_TRUE(std::isnan(by_shift[3]));  // no trial
}

TEST(Plots, TuneHeatMapCellsHaveTheirLevelAndTheBestIsFramed) {
  const std::vector<SearchDimension> dims = {{"vt_match_threshold", {0.1, 0.2}}, {"vt_shift_match", {1, 2, 3}}};
  // 0.2 to 0.7: levels (v - 0.2) / 0.5 * 255; (0.2, 3) has no trial.
  const std::vector<Json> trials = {tuneTrial(0.1, 1, 0.2), tuneTrial(0.1, 2, 0.45), tuneTrial(0.1, 3, 0.7),
                                    tuneTrial(0.2, 1, 0.3), tuneTrial(0.2, 2, nullptr)};
  const PlotSize size;
  const cv::Mat3b img = renderTunePlot(dims, trials, "auc", size);
  EXPECT_EQ(img.size(), cv::Size(size.width, size.height));
  auto inside = [&](int r, int c) {  // a pixel off the printed value, inside the cell
    const cv::Rect cell = tuneHeatMapCell(size, 2, 3, r, c);
    return img(cell.y + 4, cell.x + 4);
  };
  EXPECT_EQ(inside(0, 0), viridis(0));
  EXPECT_EQ(inside(0, 1), viridis(128));  // 127.5 rounds away from zero
  EXPECT_EQ(inside(0, 2), viridis(255));
  EXPECT_EQ(inside(1, 0), viridis(51));
  EXPECT_EQ(inside(1, 1), cv::Vec3b(128, 128, 128));  // a null metric
  EXPECT_EQ(inside(1, 2), cv::Vec3b(128, 128, 128));  // no trial
  const cv::Rect best = tuneHeatMapCell(size, 2, 3, 0, 2);
  EXPECT_EQ(img(best.y, best.x + best.width / 2), cv::Vec3b(0, 0, 255));  // red frame on the top edge
  const cv::Rect other = tuneHeatMapCell(size, 2, 3, 0, 0);
  EXPECT_NE(img(other.y, other.x + other.width / 2), cv::Vec3b(0, 0, 255));
  cv::imwrite((outDir() / "tune_heat_map.png").string(), img);
}

TEST(Plots, TunePlotOfOneOrThreeDimensionsHasOnePanelEach) {
  const std::vector<Json> trials = {tuneTrial(0.1, 1, 0.2), tuneTrial(0.2, 1, 0.4)};
  const PlotSize size{400, 300};
  const cv::Mat3b one = renderTunePlot({{"vt_match_threshold", {0.1, 0.2}}}, trials, "auc", size);
  EXPECT_EQ(one.size(), cv::Size(400, 300));
  const std::vector<SearchDimension> three = {{"a", {1}}, {"vt_match_threshold", {0.1, 0.2}}, {"vt_shift_match", {1}}};
  const cv::Mat3b img = renderTunePlot(three, trials, "auc", size);
  EXPECT_EQ(img.size(), cv::Size(400, 900));
  // The best-per-value line (blue) in the panels of the trials' dimensions only: no trial has option "a".
  const cv::Vec3b blue(180, 119, 31);
  EXPECT_LT(countColour(img(cv::Rect(0, 0, 400, 300)), blue), 60u);  // the legend's dot only
  EXPECT_GT(countColour(img(cv::Rect(0, 300, 400, 300)), blue), 200u);
  EXPECT_GT(countColour(one, blue), 200u);
  cv::imwrite((outDir() / "tune_panels.png").string(), img);
  EXPECT_THROW(renderTunePlot({}, trials, "auc", size), Error);
}

}  // namespace
}  // namespace ratvision::eval
