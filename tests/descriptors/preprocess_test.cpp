// Shared preprocessing: crop boxes at their limits, patch normalisation of
// non-square grids against a plain reference, its clip and std floor, the
// colour -> grey rule of resizedGrey and blockMeans, and standardise.
#include "descriptors/preprocess.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <iostream>
#include <string>
#include <tuple>
#include <vector>

#include "common/error.h"
#include "datasets/sequence.h"
#include "tests/support/shared_data.h"

namespace ratvision::descriptors {
namespace {

cv::Rect resolved(const Crop& crop) { return crop.resolve(cv::Size(10, 8), "t"); }

// The config error message of resolving `crop` for a 10x8 image, or "".
std::string cropError(const Crop& crop) {
  try {
    crop.resolve(cv::Size(10, 8), "t");
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kConfig);
    return e.what();
  }
  return "";
}

TEST(Crop, EveryLimitIsPixelExactOnBothSides) {
  // 10x8 image: x_min in [0, 9], y_min in [0, 7], x_max in (x_min, 10], y_max in (y_min, 8].
  EXPECT_EQ(resolved(Crop{9, -1, 7, -1}), cv::Rect(9, 7, 1, 1));  // last pixel
  EXPECT_EQ(cropError({10, -1, 0, -1}),
            "t: key 'image_crop_x_min' = 10 lies outside the image (10x8; valid range [0, 9])");
  EXPECT_EQ(cropError({0, -1, 8, -1}),
            "t: key 'image_crop_y_min' = 8 lies outside the image (10x8; valid range [0, 7])");
  EXPECT_NE(cropError({-1, -1, 0, -1}).find("'image_crop_x_min' = -1"), std::string::npos);
  EXPECT_NE(cropError({0, -1, -1, -1}).find("'image_crop_y_min' = -1"), std::string::npos);

  EXPECT_EQ(resolved(Crop{2, 10, 3, 8}), cv::Rect(2, 3, 8, 5));  // max = the image side
  EXPECT_EQ(cropError({2, 11, 3, 8}),
            "t: key 'image_crop_x_max' = 11 lies outside the image (10x8; valid range [0, 10])");
  EXPECT_EQ(cropError({2, 10, 3, 9}),
            "t: key 'image_crop_y_max' = 9 lies outside the image (10x8; valid range [0, 8])");

  EXPECT_EQ(resolved(Crop{4, 5, 6, 7}), cv::Rect(4, 6, 1, 1));  // one pixel wide and high
  EXPECT_NE(cropError({4, 4, 6, 7}).find("'image_crop_x_max' = 4"), std::string::npos);  // empty
  EXPECT_NE(cropError({4, 5, 6, 6}).find("'image_crop_y_max' = 6"), std::string::npos);  // empty
  EXPECT_EQ(resolved(Crop{}), cv::Rect(0, 0, 10, 8));  // -1: the whole image
}

// ---- Patch normalisation against a plain reference. ----

// The direct (2p+1)^2 window sums that patchNormalise replaced, kept here as
// the reference: OpenRatSLAM's loop (x outer, y inner, clamped borders), two
// passes over each window, population std.
std::vector<double> referencePatch(
    const std::vector<double>& in, int rows, int cols, int p, double min_std) {
  std::vector<double> out(in.size());
  const double total = static_cast<double>((2 * p + 1) * (2 * p + 1));
  auto at = [&](int x, int y) {
    return in[static_cast<size_t>(std::clamp(y, 0, rows - 1)) * cols + std::clamp(x, 0, cols - 1)];
  };
  for (int x = 0; x < cols; ++x) {
    for (int y = 0; y < rows; ++y) {
      double sum = 0;
      for (int px = x - p; px <= x + p; ++px)
        for (int py = y - p; py <= y + p; ++py) sum += at(px, py);
      const double mean = sum / total;
      double sq = 0;
      for (int px = x - p; px <= x + p; ++px)
        for (int py = y - p; py <= y + p; ++py) sq += (at(px, py) - mean) * (at(px, py) - mean);
      const double sd = std::sqrt(sq / total);
      double& o = out[static_cast<size_t>(y) * cols + x];
      o = sd < min_std ? 0.5 : std::max(0.0, std::min(1.0, ((at(x, y) - mean) / sd + 3.0) / 6.0));
    }
  }
  return out;
}

// patchNormalise and the reference agree at every cell to 1e-12; returns the
// largest difference.
double expectSameAsReference(const std::vector<double>& in, int rows, int cols, int p, double min_std) {
  const std::vector<double> want = referencePatch(in, rows, cols, p, min_std);
  std::vector<double> got = in;
  patchNormalise(got, rows, cols, p, min_std);
  double worst = 0;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const size_t i = static_cast<size_t>(r * cols + c);
      EXPECT_NEAR(got[i], want[i], 1e-12)
          << rows << "x" << cols << " p " << p << " min_std " << min_std << " cell (" << r << ", " << c
          << ") input " << in[i];
      worst = std::max(worst, std::abs(got[i] - want[i]));
    }
  return worst;
}

std::vector<double> randomCells(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<double> v(static_cast<size_t>(n));
  for (double& x : v) x = u(rng);
  return v;
}

void expectPatchAgrees(int rows, int cols, int p, unsigned seed) {
  const std::vector<double> in = randomCells(rows * cols, seed);
  const std::vector<double> want = referencePatch(in, rows, cols, p, 0.0);
  std::vector<double> got = in;
  patchNormalise(got, rows, cols, p, 0.0);
  int moved = 0;
  // Every cell: the four corners, the four edges and the interior.
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const size_t i = static_cast<size_t>(r * cols + c);
      EXPECT_NEAR(got[i], want[i], 1e-12)
          << rows << "x" << cols << " p " << p << " cell (" << r << ", " << c << ")";
      moved += std::abs(want[i] - in[i]) > 1e-3;
    }
  EXPECT_GT(moved, rows * cols / 2);  // the normalisation did something to compare
}

TEST(PatchNormalisation, NonSquareGridsAgreeWithAPlainReferenceAtEveryCell) {
  expectPatchAgrees(10, 60, 2, 1);  // the New College grid, more columns than rows
  expectPatchAgrees(7, 3, 2, 2);    // more rows than columns; the window is wider than the grid
  expectPatchAgrees(4, 9, 1, 3);
  expectPatchAgrees(12, 5, 3, 4);
}

TEST(PatchNormalisation, OneRowByThreeColumnsByHand) {
  // p = 1 on [0, 0.3, 0.9]: the rows clamp to row 0, so each window is its
  // three clamped columns, each counted three times.
  std::vector<double> v = {0.0, 0.3, 0.9};
  patchNormalise(v, 1, 3, 1, 0.0);
  // cell 0: columns (0, 0, 1) = 0, 0, 0.3: mean 0.1, sd sqrt(0.02); z = -1/sqrt(2).
  EXPECT_NEAR(v[0], (3 - 1 / std::sqrt(2.0)) / 6, 1e-12);  // 0.382149
  // cell 1: 0, 0.3, 0.9: mean 0.4, sd sqrt(0.14); z = -0.1 / 0.374166.
  EXPECT_NEAR(v[1], (3 - 0.1 / std::sqrt(0.14)) / 6, 1e-12);  // 0.455457
  // cell 2: columns (1, 2, 2) = 0.3, 0.9, 0.9: mean 0.7, sd sqrt(0.08); z = +1/sqrt(2).
  EXPECT_NEAR(v[2], (3 + 1 / std::sqrt(2.0)) / 6, 1e-12);  // 0.617851
}

// A 5x5 grid whose centre window (p = 2) is the whole grid: `ones` cells at
// 1 (the centre among them when centre_on) and the rest 0.
std::vector<double> twoLevel(int ones, bool centre_on) {
  std::vector<double> v(25, centre_on ? 0.0 : 1.0);
  v[12] = centre_on ? 1.0 : 0.0;
  const int others = centre_on ? ones - 1 : 25 - ones - 1;
  for (int k = 0; k < others; ++k)
    v[static_cast<size_t>(k)] = centre_on ? 1.0 : 0.0;  // cells of row 0
  return v;
}

TEST(PatchNormalisation, ClipsTheZScoreAtPlusMinusThree) {
  // The centre's |z| is sqrt((25 - k) / k), k the cells at the centre's
  // level (itself included): k = 3 gives 2.708 (inside +-3), k = 2 gives
  // 3.391 (outside, clipped).
  std::vector<double> v = twoLevel(3, true);
  patchNormalise(v, 5, 5, 2, 0.0);
  EXPECT_NEAR(v[12], (std::sqrt(22.0 / 3) + 3) / 6, 1e-12);  // 0.951335, just inside
  v = twoLevel(2, true);
  patchNormalise(v, 5, 5, 2, 0.0);
  EXPECT_DOUBLE_EQ(v[12], 1.0);  // (3.391 + 3) / 6 = 1.065 clipped to 1
  v = twoLevel(22, false);       // three zeros, the centre among them
  patchNormalise(v, 5, 5, 2, 0.0);
  EXPECT_NEAR(v[12], (3 - std::sqrt(22.0 / 3)) / 6, 1e-12);  // 0.048665
  v = twoLevel(23, false);                                   // two zeros
  patchNormalise(v, 5, 5, 2, 0.0);
  EXPECT_DOUBLE_EQ(v[12], 0.0);  // -0.065 clipped to 0
}

TEST(PatchNormalisation, WindowsBelowTheStdFloorBecomeOneHalf) {
  // Three ones among 25: sd = sqrt(0.12 * 0.88) = 0.32496.
  std::vector<double> v = twoLevel(3, true);
  patchNormalise(v, 5, 5, 2, 0.30);  // floor below the sd: the z-score
  EXPECT_NEAR(v[12], (std::sqrt(22.0 / 3) + 3) / 6, 1e-12);
  v = twoLevel(3, true);
  patchNormalise(v, 5, 5, 2, 0.35);  // floor above it: 0.5
  EXPECT_DOUBLE_EQ(v[12], 0.5);
}

TEST(PatchNormalisation, EveryGridAndRadiusAgreesWithTheDirectSumsAtEveryCell) {
  // Windows wider than the grid (p >= rows or cols), one row, one column;
  // 1x1 is a flat window (below).
  unsigned seed = 10;
  for (int rows : {1, 2, 3, 5, 10, 32})
    for (int cols : {1, 2, 4, 7, 60, 64})
      for (int p : {1, 2, 3, 8, 40}) {
        if (rows * cols == 1) continue;
        expectSameAsReference(randomCells(rows * cols, ++seed), rows, cols, p, 0.0);
      }
}

TEST(PatchNormalisation, AgreesFarFromZero) {
  // 1e6 + k/1024: the reference's sums are exact here, so it is the true
  // value; E[x^2] - E[x]^2 in doubles would lose the variance (x^2 ~ 1e12,
  // whose rounding step 1e-4 exceeds the window variance 0.08).
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> k(0, 1023);
  for (auto [rows, cols, p] : {std::tuple{10, 60, 2}, {32, 64, 8}, {5, 3, 4}, {1, 9, 2}}) {
    std::vector<double> v(static_cast<size_t>(rows * cols));
    for (double& x : v) x = 1e6 + k(rng) / 1024.0;
    expectSameAsReference(v, rows, cols, p, 0.0);
  }
}

TEST(PatchNormalisation, StdExactlyAtTheFloorIsKept) {
  // 3x3, p = 1: the centre's window is the whole grid, mean 0.5, deviations
  // +-3/16 (two each) and 0 (five): var 4 * 9/256 / 9 = 1/64, sd exactly
  // 1/8. The centre (0.6875) has z = 1.5 -> (1.5 + 3) / 6 = 0.75.
  const std::vector<double> v = {0.6875, 0.5, 0.3125, 0.5, 0.6875, 0.5, 0.3125, 0.5, 0.5};
  std::vector<double> at = v;
  patchNormalise(at, 3, 3, 1, 0.125);  // sd == floor: not below it, the z-score
  EXPECT_EQ(at[4], 0.75);
  std::vector<double> above = v;
  patchNormalise(above, 3, 3, 1, std::nextafter(0.125, 1.0));  // one step above sd: 0.5
  EXPECT_EQ(above[4], 0.5);
  expectSameAsReference(v, 3, 3, 1, 0.125);
  expectSameAsReference(v, 3, 3, 1, std::nextafter(0.125, 1.0));
}

TEST(PatchNormalisation, FlatWindows) {
  // A flat window has sd 0: below any positive floor it is 0.5, whatever
  // its value (0.1 and 77/255 are not binary fractions).
  for (double level : {0.1, 77 / 255.0, 0.5}) {
    std::vector<double> v(54, level);
    expectSameAsReference(v, 6, 9, 2, 1e-6);
    patchNormalise(v, 6, 9, 2, 1e-6);
    for (double x : v) EXPECT_EQ(x, 0.5) << level;
  }
  // With no floor a flat window is 0 / 0, which the clip turns into 1 (as
  // OpenRatSLAM does). Only levels whose sums are exact have a defined
  // result; elsewhere the direct sums give rounding noise (docs/descriptors.md).
  for (double level : {0.0, 0.5, 1.0}) {
    std::vector<double> v(54, level);
    expectSameAsReference(v, 6, 9, 2, 0.0);
    patchNormalise(v, 6, 9, 2, 0.0);
    for (double x : v) EXPECT_EQ(x, 1.0) << level;
  }
  // Flat and textured windows in one grid: the left half is 0.2, the right
  // half random; windows wholly in the left half are flat.
  std::vector<double> v = randomCells(8 * 12, 99);
  for (int r = 0; r < 8; ++r)
    for (int c = 0; c < 6; ++c) v[static_cast<size_t>(r * 12 + c)] = 0.2;
  expectSameAsReference(v, 8, 12, 2, 1e-6);
  patchNormalise(v, 8, 12, 2, 1e-6);
  EXPECT_EQ(v[0], 0.5);       // window columns 0..2: flat
  EXPECT_EQ(v[3], 0.5);       // columns 1..5: still flat
  EXPECT_NE(v[4], 0.5);       // columns 2..6: one textured column
}

TEST(PatchNormalisation, RealNordlandFramesAgreeWithTheDirectSums) {
  // 64x32 frames as whole-image 64x32 templates (one cell per pixel), at the
  // radii of the presets and the literature's p = 8. The floor 1e-9 turns
  // only flat windows into 0.5 (any other window of 8-bit grey values has
  // sd >= 1e-3 / 255): with no floor their value is rounding noise.
  const auto root = testing::sharedData("nordland-64x32");
  RATVISION_REQUIRE_SHARED_DATA(root / "winter");
  auto seq = datasets::openImageFolder(root / "winter");
  double worst = 0;
  int frames = 0;
  for (size_t f = 0; f < seq->size(); f += 40, ++frames) {
    const cv::Mat image = seq->frame(f);
    ASSERT_EQ(image.size(), cv::Size(64, 32));
    const std::vector<double> cells = blockMeans(image, cv::Rect(0, 0, 64, 32), 64, 32);
    for (int p : {1, 2, 4, 8}) worst = std::max(worst, expectSameAsReference(cells, 32, 64, p, 1e-9));
  }
  EXPECT_EQ(frames, 30);
  EXPECT_LT(worst, 1e-12);
  std::cout << "largest difference from the direct sums: " << worst << "\n";
}

// ---- Colour to grey: (R + G + B) / 3 on every holistic path. ----

TEST(ResizedGrey, ColourIsTheChannelMeanNotOneChannel) {
  cv::Mat3b c(1, 3);
  c(0, 0) = {10, 200, 30};  // B, G, R: (10 + 200 + 30) / 3 = 80; green alone would be 200
  c(0, 1) = {255, 0, 0};    // blue only: 85
  c(0, 2) = {0, 0, 255};    // red only: 85
  const cv::Mat1f g = resizedGrey(c, c.size());
  ASSERT_EQ(g.size(), c.size());
  EXPECT_FLOAT_EQ(g(0, 0), 80 / 255.0f);
  EXPECT_FLOAT_EQ(g(0, 1), 85 / 255.0f);
  EXPECT_FLOAT_EQ(g(0, 2), 85 / 255.0f);
  const cv::Mat1b grey(1, 2, uint8_t{51});
  EXPECT_FLOAT_EQ(resizedGrey(grey, grey.size())(0, 1), 0.2f);  // 51 / 255
}

TEST(ResizedGrey, ResizedColourBlocksKeepTheirChannelMean) {
  // 8x6 of uniform 2x2 blocks, area-resized to 4x3: each output pixel is one
  // block, exactly, and its grey value the mean of the block's channels.
  cv::Mat3b c(6, 8);
  for (int y = 0; y < 6; ++y)
    for (int x = 0; x < 8; ++x) {
      const int bx = x / 2, by = y / 2;
      c(y, x) = cv::Vec3b(static_cast<uint8_t>(20 * bx),
                          static_cast<uint8_t>(90 + 40 * by),
                          static_cast<uint8_t>(7 * bx * by));
    }
  const cv::Mat1f g = resizedGrey(c, {4, 3});
  ASSERT_EQ(g.size(), cv::Size(4, 3));
  for (int by = 0; by < 3; ++by)
    for (int bx = 0; bx < 4; ++bx) {
      const double mean =
          (20 * bx + 90 + 40 * by + 7 * bx * by) / 3.0;  // e.g. (3, 2): (60 + 170 + 42) / 3
      EXPECT_NEAR(g(by, bx), mean / 255.0, 1e-6) << bx << " " << by;
    }
}

TEST(ResizedGrey, ShrinkingAveragesTheWholeArea) {
  // 8x4 -> 2x1: each output pixel is the mean of a 4x4 block, so a lone
  // bright pixel counts 1/16; bilinear sampling at the block centre (1.5,
  // 1.5) would not see pixel (0, 0) at all.
  cv::Mat1b g(4, 8, uint8_t{0});
  g(0, 0) = 160;  // block 0: 160 / 16 = 10
  g(3, 7) = 80;   // block 1: 80 / 16 = 5
  const cv::Mat1f a = resizedGrey(g, {2, 1});
  EXPECT_FLOAT_EQ(a(0, 0), 10 / 255.0f);
  EXPECT_FLOAT_EQ(a(0, 1), 5 / 255.0f);
  cv::Mat3b c(4, 8, cv::Vec3b(0, 0, 0));
  c(0, 0) = {240, 96, 144};  // per channel 15, 6, 9: grey 10
  const cv::Mat1f b = resizedGrey(c, {2, 1});
  EXPECT_FLOAT_EQ(b(0, 0), 10 / 255.0f);
  EXPECT_FLOAT_EQ(b(0, 1), 0.0f);
}

TEST(BlockMeans, ColourBlocksAreTheChannelMean) {
  // Two 2x1 cells of BGR pixels whose green differs from the channel mean.
  cv::Mat3b c(1, 4);
  c(0, 0) = {10, 200, 30};  // sum 240
  c(0, 1) = {40, 50, 60};   // sum 150
  c(0, 2) = {0, 255, 0};    // sum 255
  c(0, 3) = {90, 0, 90};    // sum 180
  const auto cells = blockMeans(c, cv::Rect(0, 0, 4, 1), 2, 1);
  ASSERT_EQ(cells.size(), 2u);
  EXPECT_NEAR(cells[0], (240 + 150) / 765.0 / 2, 1e-15);  // 0.254902
  EXPECT_NEAR(cells[1], (255 + 180) / 765.0 / 2, 1e-15);  // 0.284314
}

TEST(Standardise, DividesByTheStdOrItsFloorWhicheverIsLarger) {
  // [1 2 3 4]: mean 2.5, population variance (2.25 + 0.25 + 0.25 + 2.25) / 4 = 1.25.
  cv::Mat1f a = (cv::Mat1f(1, 4) << 1, 2, 3, 4);
  EXPECT_NEAR(standardise(a, 1.0), std::sqrt(1.25), 1e-12);  // floor 1 < sd 1.118
  for (int x = 0; x < 4; ++x) EXPECT_NEAR(a(0, x), (x + 1 - 2.5) / std::sqrt(1.25), 1e-6);
  cv::Mat1f b = (cv::Mat1f(1, 4) << 1, 2, 3, 4);
  EXPECT_NEAR(standardise(b, 2.0), std::sqrt(1.25), 1e-12);  // floor 2 > sd: divide by 2
  const float want[4] = {-0.75f, -0.25f, 0.25f, 0.75f};
  for (int x = 0; x < 4; ++x) EXPECT_FLOAT_EQ(b(0, x), want[x]);
}

}  // namespace
}  // namespace ratvision::descriptors
