#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "common/error.h"
#include "descriptors/descriptor.h"
#include "descriptors/intensity_profile.h"
#include "descriptors/preprocess.h"

namespace ratvision::descriptors {
namespace {

cv::Mat grey(int rows, int cols, std::initializer_list<int> values) {
  cv::Mat m(rows, cols, CV_8UC1);
  auto it = values.begin();
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols; ++x) m.at<uint8_t>(y, x) = static_cast<uint8_t>(*it++);
  return m;
}

TEST(BlockMeans, HandComputedGrey) {
  // 5 columns, 2 cells of 2 columns each: the fifth column is dropped.
  cv::Mat m = grey(2, 5, {0, 51, 102, 153, 255,  //
                          51, 102, 153, 204, 255});
  auto cells = blockMeans(m, cv::Rect(0, 0, 5, 2), 2, 1);
  ASSERT_EQ(cells.size(), 2u);
  EXPECT_DOUBLE_EQ(cells[0], (0 + 51 + 51 + 102) / 255.0 / 4);
  EXPECT_DOUBLE_EQ(cells[1], (102 + 153 + 153 + 204) / 255.0 / 4);
}

TEST(BlockMeans, ColourIsTheChannelMean) {
  cv::Mat c(1, 2, CV_8UC3);
  c.at<cv::Vec3b>(0, 0) = {30, 60, 90};
  c.at<cv::Vec3b>(0, 1) = {255, 0, 0};
  auto cells = blockMeans(c, cv::Rect(0, 0, 2, 1), 2, 1);
  EXPECT_DOUBLE_EQ(cells[0], 180 / 765.0);
  EXPECT_DOUBLE_EQ(cells[1], 255 / 765.0);
}

TEST(BlockMeans, CropSelectsTheBox) {
  cv::Mat m = grey(2, 3, {255, 0, 0, 0, 0, 0});
  auto cells = blockMeans(m, cv::Rect(1, 0, 2, 2), 1, 1);
  EXPECT_DOUBLE_EQ(cells[0], 0.0);
}

TEST(Normalisation, GlobalSetsTheMeanAndClips) {
  std::vector<double> v = {0.1, 0.2, 0.3};
  globalNormalise(v, 0.4);
  EXPECT_NEAR(std::accumulate(v.begin(), v.end(), 0.0) / 3, 0.4, 1e-12);
  std::vector<double> w = {0.0, 0.0, 0.9};
  globalNormalise(w, 0.5);  // 0.9 * 0.5 / 0.3 = 1.5 clips to 1
  EXPECT_DOUBLE_EQ(w[2], 1.0);
}

TEST(Normalisation, SumToOne) {
  std::vector<double> v = {1, 2, 5};
  sumNormalise(v);
  EXPECT_DOUBLE_EQ(v[0], 0.125);
  EXPECT_DOUBLE_EQ(v[2], 0.625);
  std::vector<double> zero = {0, 0};
  sumNormalise(zero);
  EXPECT_EQ(zero[0], 0.0);
}

TEST(Normalisation, PatchHandComputedCorner) {
  // 2x2 grid, p = 1: the window of the corner (0,0) with clamped borders
  // holds a 4 times, b and c twice, d once: 9 cells.
  const double a = 0.1, b = 0.5, c = 0.3, d = 0.9;
  std::vector<double> v = {a, b, c, d};
  const double mean = (4 * a + 2 * b + 2 * c + d) / 9;
  const double var = (4 * (a - mean) * (a - mean) + 2 * (b - mean) * (b - mean) +
                      2 * (c - mean) * (c - mean) + (d - mean) * (d - mean)) / 9;
  patchNormalise(v, 2, 2, 1, 0.0);
  EXPECT_NEAR(v[0], ((a - mean) / std::sqrt(var) + 3) / 6, 1e-12);
  std::vector<double> flat = {0.2, 0.2, 0.2, 0.2};
  patchNormalise(flat, 2, 2, 1, 0.01);
  EXPECT_DOUBLE_EQ(flat[3], 0.5);
}

IntensityProfile make(const Json& j) {
  return IntensityProfile(optionsFromJson<IntensityProfileOptions>(j, "test"));
}

cv::Mat texture(int rows, int cols, int seed) {
  cv::Mat m(rows, cols, CV_8UC1);
  cv::RNG rng(seed);
  rng.fill(m, cv::RNG::UNIFORM, 0, 128);
  return m;
}

TEST(IntensityProfile, GlobalNormalisationIsInvariantToGain) {
  // Values below 128 doubled exactly: the normalised template is unchanged.
  cv::Mat m = texture(40, 60, 1);
  cv::Mat bright = m * 2;
  auto p = make({{"template_x_size", 12}, {"template_y_size", 4}, {"vt_normalisation", 0.3}, {"vt_shift_match", 2}});
  auto a = p.computeDense(m), b = p.computeDense(bright);
  for (size_t i = 0; i < a.values.size(); ++i) EXPECT_NEAR(a.values[i], b.values[i], 1e-12);
  auto raw = make({{"template_x_size", 12}, {"template_y_size", 4}, {"vt_normalisation", 0}, {"vt_shift_match", 2}});
  EXPECT_NEAR(raw.computeDense(bright).values[0], 2 * raw.computeDense(m).values[0], 1e-12);
}

TEST(IntensityProfile, ShiftingTheImageByABlockShiftsTheColumns) {
  cv::Mat m = texture(20, 60, 2);
  cv::Mat shifted(20, 60, CV_8UC1, cv::Scalar(0));
  m.colRange(0, 55).copyTo(shifted.colRange(5, 60));
  auto p = make({{"template_x_size", 12}, {"template_y_size", 2}, {"vt_normalisation", 0}, {"vt_shift_match", 2}});
  auto a = p.computeDense(m), b = p.computeDense(shifted);
  for (int y = 0; y < 2; ++y)
    for (int x = 1; x < 12; ++x) EXPECT_DOUBLE_EQ(b.values[y * 12 + x], a.values[y * 12 + x - 1]);
}

TEST(IntensityProfile, ColumnProfileSumsToOne) {
  cv::Mat m = texture(30, 64, 3);
  auto p = make({{"template_x_size", 64}, {"template_y_size", 1}, {"vt_normalisation", 0},
                 {"profile_sum_normalisation", true}});
  auto d = p.computeDense(m);
  EXPECT_EQ(d.rows, 1);
  EXPECT_EQ(d.cols, 64);
  EXPECT_NEAR(std::accumulate(d.values.begin(), d.values.end(), 0.0), 1.0, 1e-12);
  // Column 0's share is its column sum over the total.
  double total = cv::sum(m)[0], col = cv::sum(m.col(0))[0];
  EXPECT_NEAR(d.values[0], col / total, 1e-12);
}

std::string configError(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kConfig);
    return e.what();
  }
  return "no error";
}

TEST(IntensityProfile, RejectsNonsenseOptions) {
  EXPECT_NE(configError([] { make({{"template_x_size", -3}}); }).find("'template_x_size' = -3"),
            std::string::npos);
  EXPECT_NE(configError([] { make({{"template_x_size", 60}, {"vt_shift_match", 30}}); }).find("vt_shift_match"),
            std::string::npos);
  EXPECT_NE(configError([] { make({{"vt_match_treshold", 0.1}}); }).find("valid keys: image_crop_x_min"),
            std::string::npos);
  EXPECT_NE(configError([] { make({{"image_crop_x_min", 50}, {"image_crop_x_max", 40}}); }).find("image_crop_x_max"),
            std::string::npos);
  EXPECT_NE(configError([] { Descriptor::create("sift", Json::object()); }).find("valid descriptors: intensity_profile"),
            std::string::npos);
}

TEST(IntensityProfile, CropOutsideTheImageNamesTheKey) {
  auto p = make({{"image_crop_x_min", 40}, {"image_crop_x_max", 600}});
  const std::string m = configError([&] { p.checkImageSize(cv::Size(320, 240)); });
  EXPECT_NE(m.find("'image_crop_x_max' = 600 lies outside the image (320x240"), std::string::npos);
  auto q = make({{"template_x_size", 60}});
  EXPECT_NE(configError([&] { q.checkImageSize(cv::Size(32, 32)); }).find("template_x_size"), std::string::npos);
}

}  // namespace
}  // namespace ratvision::descriptors
