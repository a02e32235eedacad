#include "descriptors/intensity_profile.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <random>

#include "common/error.h"
#include "descriptors/descriptor.h"
#include "descriptors/preprocess.h"
#include "descriptors/presets.h"
#include "tests/support/colour_frames.h"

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

// Grey values in [40, 215], so every offset above stays in [0, 255].
cv::Mat1b midTexture(int rows, int cols, int seed) {
  cv::Mat1b m(rows, cols);
  cv::RNG rng(seed);
  rng.fill(m, cv::RNG::UNIFORM, 40, 216);
  return m;
}

TEST(IntensityProfile, ColourFrameIsItsChannelMeanOnTheTemplateAndTheStage) {
  const cv::Mat1b t = midTexture(40, 60, 5);
  const cv::Mat3b c = testing::colourWithMean(t, 6);
  auto p = make({{"image_crop_x_min", 6},
                 {"image_crop_y_min", 4},
                 {"template_x_size", 9},
                 {"template_y_size", 3},
                 {"vt_normalisation", 0},
                 {"vt_shift_match", 2}});
  const auto a = p.computeDense(c), b = p.computeDense(t);
  ASSERT_EQ(a.values.size(), 27u);
  for (size_t i = 0; i < a.values.size(); ++i) EXPECT_NEAR(a.values[i], b.values[i], 1e-12) << i;
  // Cell (0, 0) by hand: pixels x 6..11, y 4..15 (54 / 9 = 6 wide, 36 / 3 = 12 high).
  double sum = 0;
  for (int y = 4; y < 16; ++y)
    for (int x = 6; x < 12; ++x) sum += c(y, x)[0] + c(y, x)[1] + c(y, x)[2];
  EXPECT_NEAR(a.values[0], sum / 765.0 / 72, 1e-12);
  // The stage shows the crop in the same grey values.
  const auto stages = p.stages(c);
  ASSERT_EQ(stages.size(), 3u);
  const cv::Mat& grey = stages[0].image;
  ASSERT_EQ(grey.size(), cv::Size(54, 36));
  ASSERT_EQ(grey.type(), CV_8UC1);
  int wrong = 0;
  for (int y = 0; y < 36; ++y)
    for (int x = 0; x < 54; ++x) wrong += grey.at<uint8_t>(y, x) != t(y + 4, x + 6);
  EXPECT_EQ(wrong, 0);
  EXPECT_EQ(stages[1].image.size(), cv::Size(9 * 8, 3 * 8));  // 8 pixels per cell
}

TEST(IntensityProfile, StLuciaCropAndBlocksArePixelExact) {
  // config/openratslam_stlucia.json: crop x [40, 600), y [150, 300), 60 x 10
  // cells: blocks of 560 / 60 = 9 (the last 20 columns, 580..599, dropped) by
  // 150 / 10 = 15 pixels.
  Json o = findPreset("openratslam_stlucia").options;
  o["vt_normalisation"] = 0;  // raw cells, so one pixel moves one cell
  const auto d = Descriptor::create("intensity_profile", o);
  const cv::Mat1b base(480, 640, uint8_t{0});
  const auto values = [&](int x, int y) {
    cv::Mat1b m = base.clone();
    m(y, x) = 135;
    return std::get<DenseDescriptor>(d->compute(m)).values;
  };
  const auto changed = [&](int x, int y) {
    const auto v = values(x, y);
    std::vector<int> out;
    for (size_t i = 0; i < v.size(); ++i)
      if (v[i] != 0.0) out.push_back(static_cast<int>(i));
    return out;
  };
  EXPECT_TRUE(changed(39, 200).empty());  // left of the crop
  EXPECT_EQ(changed(40, 200),
            std::vector<int>{3 * 60 + 0});  // first column; row (200 - 150) / 15 = 3
  EXPECT_EQ(changed(579, 200), std::vector<int>{3 * 60 + 59});  // last column of the last block
  EXPECT_TRUE(changed(580, 200).empty());                       // leftover column inside the crop
  EXPECT_TRUE(changed(600, 200).empty());                       // right of the crop
  EXPECT_TRUE(changed(100, 149).empty());                       // above
  EXPECT_EQ(changed(100, 150), std::vector<int>{0 * 60 + 6});   // (100 - 40) / 9 = 6
  EXPECT_EQ(changed(100, 299), std::vector<int>{9 * 60 + 6});
  EXPECT_TRUE(changed(100, 300).empty());                     // below
  EXPECT_DOUBLE_EQ(values(40, 200)[180], 135 / 255.0 / 135);  // one pixel of 135 in a 9 x 15 block
  // With the preset's global normalisation the crop still decides alone.
  const auto g = Descriptor::create("intensity_profile", findPreset("openratslam_stlucia").options);
  cv::Mat1b m = midTexture(480, 640, 7), outside = m.clone(), inside = m.clone();
  outside.colRange(0, 40).setTo(0);
  outside.rowRange(300, 480).setTo(255);
  inside(200, 300) = static_cast<uint8_t>(255 - inside(200, 300));
  const auto gm = std::get<DenseDescriptor>(g->compute(m)).values;
  EXPECT_EQ(std::get<DenseDescriptor>(g->compute(outside)).values, gm);
  EXPECT_NE(std::get<DenseDescriptor>(g->compute(inside)).values, gm);
}

TEST(IntensityProfile, NewCollegePresetAgreesWithAPlainReference) {
  // config/openratslam_newcollege.json: 60 x 10 cells, no global
  // normalisation, patch normalisation p = 2 with no std floor.
  const auto d =
      Descriptor::create("intensity_profile", findPreset("openratslam_newcollege").options);
  const cv::Mat1b m = midTexture(40, 120, 8);  // blocks of 2 x 4 pixels
  const int rows = 10, cols = 60, p = 2;
  std::vector<double> cells(rows * cols);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      int s = 0;
      for (int y = 4 * r; y < 4 * r + 4; ++y)
        for (int x = 2 * c; x < 2 * c + 2; ++x) s += m(y, x);
      cells[static_cast<size_t>(r * cols + c)] = s / 255.0 / 8;
    }
  auto at = [&](int r, int c) {
    return cells[static_cast<size_t>(std::clamp(r, 0, rows - 1) * cols +
                                     std::clamp(c, 0, cols - 1))];
  };
  const auto got = std::get<DenseDescriptor>(d->compute(m));
  ASSERT_EQ(got.rows, rows);
  ASSERT_EQ(got.cols, cols);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      double sum = 0, sq = 0;
      for (int dr = -p; dr <= p; ++dr)
        for (int dc = -p; dc <= p; ++dc) sum += at(r + dr, c + dc);
      const double mean = sum / 25;
      for (int dr = -p; dr <= p; ++dr)
        for (int dc = -p; dc <= p; ++dc)
          sq += (at(r + dr, c + dc) - mean) * (at(r + dr, c + dc) - mean);
      const double z = (at(r, c) - mean) / std::sqrt(sq / 25);
      EXPECT_NEAR(
          got.values[static_cast<size_t>(r * cols + c)], std::clamp((z + 3) / 6, 0.0, 1.0), 1e-12)
          << "cell (" << r << ", " << c << ")";
    }
}

TEST(IntensityProfile, TemplateGridFitsTheCropUpToItsLastPixel) {
  // 60 columns need a crop at least 60 wide; 10 rows at least 10 high.
  auto p = make({{"image_crop_x_min", 5}, {"image_crop_y_min", 3}});
  EXPECT_NO_THROW(p.checkImageSize({65, 13}));
  EXPECT_EQ(configError([&] {
              p.checkImageSize({64, 13});
            }),
            "intensity_profile: key 'template_x_size' = 60 exceeds the crop width 59");
  EXPECT_EQ(configError([&] {
              p.checkImageSize({65, 12});
            }),
            "intensity_profile: key 'template_y_size' = 10 exceeds the crop height 9");
}

TEST(IntensityProfile, ShiftRangeBoundary) {
  // Non-panoramic: 2 s < X, as OpenRatSLAM, so s <= 29 for 60 columns
  // (OpenRatSLAM's own default, 60 columns with shift 25, fits) and s <= 4
  // for 10; panoramic: any s.
  EXPECT_NO_THROW(make({{"template_x_size", 60}, {"vt_shift_match", 29}}));
  EXPECT_NO_THROW(make({{"template_x_size", 60}, {"vt_shift_match", 25}}));
  EXPECT_EQ(configError([] { make({{"template_x_size", 60}, {"vt_shift_match", 30}}); }),
            "test: key 'vt_shift_match' = 30 is out of range [0, 29]");
  EXPECT_NO_THROW(make({{"template_x_size", 10}, {"template_y_size", 3}, {"vt_shift_match", 4}}));
  EXPECT_EQ(configError([] { make({{"template_x_size", 10}, {"template_y_size", 3}, {"vt_shift_match", 5}}); }),
            "test: key 'vt_shift_match' = 5 is out of range [0, 4]");
  EXPECT_NO_THROW(make({{"template_x_size", 60}, {"vt_shift_match", 40}, {"vt_panoramic", true}}));
}

}  // namespace
}  // namespace ratvision::descriptors
