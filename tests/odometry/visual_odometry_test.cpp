// The scanline visual odometry: profiles and shifts computed by hand, a
// plain reference loop of the same formulas over rendered frames, the sign
// convention, and Kyprou's vertical alignment and dead band on images
// shifted by known amounts.
#include "odometry/visual_odometry.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <opencv2/core.hpp>
#include <random>
#include <string>
#include <vector>

#include "common/error.h"
#include "datasets/synthetic_world.h"

namespace ratvision::odometry {
namespace {

constexpr double kPi = std::numbers::pi;

// A seeded random texture: its column and row means differ enough that a
// shifted copy matches only at its true shift.
cv::Mat texture(int width, int height, uint64_t seed, int channels = 1) {
  std::mt19937_64 rng(seed);
  cv::Mat m(height, width, CV_8UC(channels));
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width * channels; ++x)
      m.ptr<uint8_t>(y)[x] = static_cast<uint8_t>(rng() % 256);
  return m;
}

// The window of `big` whose top-left corner is (x, y): moving the window
// right by dx moves the content left by dx.
cv::Mat window(const cv::Mat& big, int x, int y, int width, int height) {
  return big(cv::Rect(x, y, width, height)).clone();
}

TEST(ColumnProfile, HandComputedGreyAndColour) {
  const cv::Mat1b grey = (cv::Mat1b(3, 4) << 0, 255, 51, 102, 255, 255, 51, 0, 0, 0, 51, 153);
  const std::vector<double> cols = columnProfile(grey, cv::Rect(0, 0, 4, 3));
  ASSERT_EQ(cols.size(), 4u);
  EXPECT_DOUBLE_EQ(cols[0], 1.0 / 3);  // 255 / 255 / 3
  EXPECT_DOUBLE_EQ(cols[1], 2.0 / 3);  // 510 / 255 / 3
  EXPECT_DOUBLE_EQ(cols[2], 0.2);      // 153 / 255 / 3
  EXPECT_DOUBLE_EQ(cols[3], 1.0 / 3);  // 255 / 255 / 3
  const std::vector<double> rows = rowProfile(grey, cv::Rect(0, 0, 4, 3));
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_DOUBLE_EQ(rows[0], 0.4);   // 408 / 255 / 4
  EXPECT_DOUBLE_EQ(rows[1], 0.55);  // 561 / 255 / 4
  EXPECT_DOUBLE_EQ(rows[2], 0.2);   // 204 / 255 / 4
  // A sub-box: columns 1..2 of rows 1..2.
  const std::vector<double> sub = columnProfile(grey, cv::Rect(1, 1, 2, 2));
  ASSERT_EQ(sub.size(), 2u);
  EXPECT_DOUBLE_EQ(sub[0], 0.5);  // (255 + 0) / 255 / 2
  EXPECT_DOUBLE_EQ(sub[1], 0.2);  // (51 + 51) / 255 / 2
  // Colour: the mean of the three channels, whatever their order.
  cv::Mat3b colour(2, 2, cv::Vec3b(0, 0, 0));
  colour(0, 0) = cv::Vec3b(255, 0, 0);
  colour(1, 0) = cv::Vec3b(0, 51, 204);
  colour(0, 1) = cv::Vec3b(255, 255, 255);
  const std::vector<double> c = columnProfile(colour, cv::Rect(0, 0, 2, 2));
  EXPECT_DOUBLE_EQ(c[0], (255.0 + 255.0) / 765.0 / 2);
  EXPECT_DOUBLE_EQ(c[1], 765.0 / 765.0 / 2);
}

TEST(BestShift, HandComputedShiftsAndDifferences) {
  // A bump at 2 moved to 3: the content moved right by one, shift +1.
  const std::vector<double> prev{0, 0, 1, 0, 0, 0};
  const std::vector<double> right{0, 0, 0, 1, 0, 0};
  ProfileShift s = bestShift(right, prev, 3);
  EXPECT_EQ(s.shift, 1);
  EXPECT_EQ(s.difference, 0.0);
  s = bestShift(prev, right, 3);
  EXPECT_EQ(s.shift, -1);
  // Nonzero best difference, by hand: prev {0.2, 0.4, 0.6, 0.8}, cur {0.4,
  // 0.6, 0.9, 0.9}. Shift 0: (0.2 + 0.2 + 0.3 + 0.1) / 4 = 0.2; -1 (cur[k]
  // with prev[k+1]): (0 + 0 + 0.1) / 3 = 0.0333; +1 (cur[k+1] with
  // prev[k]): (0.4 + 0.5 + 0.3) / 3 = 0.4.
  s = bestShift({0.4, 0.6, 0.9, 0.9}, {0.2, 0.4, 0.6, 0.8}, 2);
  EXPECT_EQ(s.shift, -1);
  EXPECT_NEAR(s.difference, 0.1 / 3, 1e-15);
  // The overlap shrinks with the shift and the sum is divided by it.
  // cur {1, 0, 0, 0} against zeros: 0.25 at 0, 1/3, 1/2 and 1 at -1, -2,
  // -3 (cur[0] always compared), 0 at +1 (cur[1..3] only), the first zero.
  s = bestShift({1, 0, 0, 0}, {0, 0, 0, 0}, 4);
  EXPECT_EQ(s.shift, 1);
  EXPECT_EQ(s.difference, 0.0);
}

TEST(BestShift, RangeIsBelowMaxShiftAndTiesGoToTheSmallerNegativeShift) {
  std::vector<double> prev(40), cur(40);
  for (int i = 0; i < 40; ++i) prev[i] = (i * 37 % 11) / 10.0;
  // Content moved right by 5: found with max_shift 6 (|s| < 6), not with 5.
  for (int i = 0; i < 40; ++i) cur[i] = i >= 5 ? prev[i - 5] : 0.5;
  EXPECT_EQ(bestShift(cur, prev, 6).shift, 5);
  EXPECT_NE(bestShift(cur, prev, 5).shift, 5);
  // A constant profile matches at every shift: 0 is tried first.
  const std::vector<double> flat(10, 0.5);
  EXPECT_EQ(bestShift(flat, flat, 5).shift, 0);
  // {0, 1, 0} against {1, 0, 1}: -1 and +1 both give 0 over two columns;
  // the negative one is tried first and a tie does not replace it.
  const ProfileShift t = bestShift({0, 1, 0}, {1, 0, 1}, 2);
  EXPECT_EQ(t.shift, -1);
  EXPECT_EQ(t.difference, 0.0);
  // A lower difference at a larger shift does replace it.
  EXPECT_EQ(bestShift({0, 0, 1, 0, 0}, {1, 0, 0, 0, 0}, 3).shift, 2);
}

// The plain reference: the profile pixel by pixel with at<>(), and the
// search as Kyprou's eq. 3.14, f(s) = mean over n - |s| columns of
// |cur[k + max(s, 0)] - prev[k + max(-s, 0)]|, for s = 0, -1, ..., -(m-1),
// then 0, 1, ..., m-1, keeping the first lowest.
std::vector<double> referenceProfile(const cv::Mat& image, cv::Rect box) {
  std::vector<double> p;
  for (int x = box.x; x < box.x + box.width; ++x) {
    double sum = 0;
    for (int y = box.y; y < box.y + box.height; ++y) {
      if (image.channels() == 1) {
        sum += image.at<uint8_t>(y, x);
      } else {
        const cv::Vec3b& v = image.at<cv::Vec3b>(y, x);
        sum += v[0] + v[1] + v[2];
      }
    }
    p.push_back(sum / (255.0 * image.channels()) / box.height);
  }
  return p;
}

ProfileShift referenceShift(const std::vector<double>& cur,
                            const std::vector<double>& prev,
                            int m) {
  const int n = static_cast<int>(cur.size());
  std::vector<int> order;
  order.reserve(2 * static_cast<size_t>(m));
  for (int o = 0; o < m; ++o) order.push_back(-o);
  for (int o = 0; o < m; ++o) order.push_back(o);
  ProfileShift best{0, 1e300};
  for (int s : order) {
    double sum = 0;
    for (int k = 0; k < n - std::abs(s); ++k)
      sum += std::fabs(cur[k + std::max(s, 0)] - prev[k + std::max(-s, 0)]);
    const double f = sum / (n - std::abs(s));
    if (f < best.difference) best = {s, f};
  }
  return best;
}

TEST(VisualOdometry, AgreesWithAPlainReferenceLoopOnRenderedFrames) {
  datasets::SynthOptions synth;
  synth.laps = 1;
  synth.shake_px = 1.5;  // varied shifts, both signs
  const datasets::SyntheticWorld world(synth);
  VisualOdometryOptions o;
  o.vrot_image_x_min = 10;
  o.vrot_image_x_max = 300;
  o.vrot_image_y_min = 50;
  o.vrot_image_y_max = 125;
  o.vtrans_image_x_min = 30;
  o.vtrans_image_y_min = 140;
  o.vtrans_image_y_max = 230;
  o.camera_fov_deg = 75;
  o.camera_hz = 12.5;
  o.vtrans_scaling = 120;
  o.vtrans_max = 4.0;  // caps some frames
  for (bool grey : {false, true}) {
    SCOPED_TRACE(grey ? "grey" : "BGR");
    VisualOdometry vo(o);
    std::vector<double> prev_t, prev_r;
    int capped = 0, turning = 0;
    for (size_t f = 50; f < 110; ++f) {  // a straight, a corner (frames 74-85) and a straight
      cv::Mat image = world.render(f);
      if (grey) cv::extractChannel(image, image, 1);
      const OdometryStep step = vo.step(image);
      const std::vector<double> t = referenceProfile(image, {30, 140, 290, 90});
      const std::vector<double> r = referenceProfile(image, {10, 50, 290, 75});
      if (prev_t.empty()) prev_t = t, prev_r = r;
      const ProfileShift st = referenceShift(t, prev_t, 40);
      const ProfileShift sr = referenceShift(r, prev_r, 40);
      prev_t = t;
      prev_r = r;
      const VisualOdometryDetail& d = vo.lastDetail();
      ASSERT_EQ(d.vrot_shift, sr.shift) << "frame " << f;
      ASSERT_EQ(d.vtrans_shift, st.shift) << "frame " << f;
      ASSERT_EQ(d.vrot_difference, sr.difference) << "frame " << f;
      ASSERT_EQ(d.vtrans_difference, st.difference) << "frame " << f;
      EXPECT_DOUBLE_EQ(step.vrot, sr.shift * (75.0 / 320) * 12.5 * kPi / 180) << "frame " << f;
      EXPECT_DOUBLE_EQ(step.vtrans, std::min(4.0, 120 * st.difference)) << "frame " << f;
      capped += step.vtrans == 4.0;
      turning += std::abs(sr.shift) > 20;
    }
    EXPECT_GT(capped, 0);
    EXPECT_GT(turning, 5);
  }
}

TEST(VisualOdometry, FirstFrameIsComparedWithItself) {
  VisualOdometryOptions o;
  VisualOdometry vo(o);
  const OdometryStep s = vo.step(texture(100, 20, 1));
  EXPECT_EQ(s.vtrans, 0.0);
  EXPECT_EQ(s.vrot, 0.0);
  EXPECT_EQ(vo.lastDetail().vrot_shift, 0);
  EXPECT_EQ(vo.frames(), 1u);
}

TEST(VisualOdometry, ContentMovingRightIsALeftTurnAtFovOverWidthPerPixel) {
  // A 100-column view of a wide texture; the window moves left by 4, so
  // the content moves right by 4: a turn to the left, counter-clockwise.
  const cv::Mat big = texture(200, 30, 7);
  VisualOdometryOptions o;  // whole image, fov 50, 10 Hz, slen 40
  VisualOdometry vo(o);
  vo.step(window(big, 50, 0, 100, 30));
  OdometryStep s = vo.step(window(big, 46, 0, 100, 30));
  EXPECT_EQ(vo.lastDetail().vrot_shift, 4);
  EXPECT_EQ(vo.lastDetail().vrot_difference, 0.0);
  EXPECT_DOUBLE_EQ(s.vrot, 4 * 50.0 / 100 * 10 * kPi / 180);  // 3.49 rad/s
  EXPECT_EQ(s.vtrans, 0.0);                  // the translation crop matches exactly too
  s = vo.step(window(big, 55, 0, 100, 30));  // content moves left by 9: a right turn
  EXPECT_EQ(vo.lastDetail().vrot_shift, -9);
  EXPECT_DOUBLE_EQ(s.vrot, -9 * 50.0 / 100 * 10 * kPi / 180);
}

TEST(VisualOdometry, RotationUsesTheWholeImageWidthNotTheCrops) {
  const cv::Mat big = texture(300, 30, 8);
  VisualOdometryOptions o;
  o.vrot_image_x_min = 50;
  o.vrot_image_x_max = 150;  // 100 columns of a 200-column image
  o.camera_fov_deg = 60;
  VisualOdometry vo(o);
  vo.step(window(big, 50, 0, 200, 30));
  const OdometryStep s = vo.step(window(big, 47, 0, 200, 30));
  EXPECT_EQ(vo.lastDetail().vrot_shift, 3);
  EXPECT_DOUBLE_EQ(s.vrot, 3 * 60.0 / 200 * 10 * kPi / 180);
}

TEST(VisualOdometry, SpeedIsTheTranslationCropsMinimumDifferenceScaledAndCapped) {
  // Grey 50 with a stripe of 150 in columns 38-42; frame 2 adds 51 grey
  // levels to the translation crop's rows 20-40. At shift 0 every column
  // differs by 51 / 255 = 0.2; at any other shift the stripe meets the
  // background somewhere (0.59 a column) and the mean is higher.
  cv::Mat1b a(40, 80, uint8_t{50});
  a.colRange(38, 43).setTo(150);
  cv::Mat1b b = a.clone();
  b.rowRange(20, 40) += 51;
  VisualOdometryOptions o;
  o.vtrans_image_y_min = 20;
  o.vrot_image_y_max = 20;
  o.vtrans_scaling = 10;
  VisualOdometry vo(o);
  vo.step(a);
  OdometryStep s = vo.step(b);
  EXPECT_EQ(vo.lastDetail().vtrans_shift, 0);
  EXPECT_NEAR(vo.lastDetail().vtrans_difference, 0.2, 1e-12);
  EXPECT_NEAR(s.vtrans, 2.0, 1e-11);
  EXPECT_EQ(s.vrot, 0.0);
  o.vtrans_max = 1.5;
  VisualOdometry capped(o);
  capped.step(a);
  EXPECT_EQ(capped.step(b).vtrans, 1.5);
}

TEST(VisualOdometry, DeadBandZeroesShiftsBelowItOnly) {
  const cv::Mat big = texture(200, 30, 9);
  for (int band : {0, 3, 4}) {
    SCOPED_TRACE(band);
    VisualOdometryOptions o;
    o.horizontal_deadband_px = band;
    VisualOdometry vo(o);
    vo.step(window(big, 50, 0, 100, 30));
    const OdometryStep s = vo.step(window(big, 47, 0, 100, 30));  // shift +3
    EXPECT_EQ(vo.lastDetail().vrot_shift, 3);                     // reported before the band
    EXPECT_EQ(s.vrot, band > 3 ? 0.0 : 3 * 50.0 / 100 * 10 * kPi / 180);
    const OdometryStep back = vo.step(window(big, 50, 0, 100, 30));  // shift -3
    EXPECT_EQ(back.vrot, band > 3 ? 0.0 : -3 * 50.0 / 100 * 10 * kPi / 180);
    EXPECT_EQ(back.vtrans, 0.0);
  }
}

TEST(VerticalAlign, FindsKnownVerticalShiftsAndRemovesTheirDifference) {
  // 120 x 60 views of a larger texture; the rotation crop is rows 20-40, the
  // translation crop rows 25-50, both clear of the edges by 10 rows or more.
  const cv::Mat big = texture(220, 120, 11, 3);
  VisualOdometryOptions o;
  o.vrot_image_y_min = 20;
  o.vrot_image_y_max = 40;
  o.vtrans_image_y_min = 25;
  o.vtrans_image_y_max = 50;
  o.vertical_align = true;
  o.vertical_search_px = 8;
  VisualOdometry vo(o);
  vo.step(window(big, 50, 30, 120, 60));
  EXPECT_EQ(vo.lastDetail().vrot_vertical, 0);
  // The window moves down 3 rows (content up 3) and left 5 columns (content
  // right 5): the crops follow the content up by 3 and match exactly.
  OdometryStep s = vo.step(window(big, 45, 33, 120, 60));
  EXPECT_EQ(vo.lastDetail().vrot_vertical, -3);
  EXPECT_EQ(vo.lastDetail().vtrans_vertical, -3);
  EXPECT_EQ(vo.lastDetail().vrot_shift, 5);
  EXPECT_EQ(vo.lastDetail().vrot_difference, 0.0);
  EXPECT_EQ(s.vtrans, 0.0);
  EXPECT_DOUBLE_EQ(s.vrot, 5 * 50.0 / 120 * 10 * kPi / 180);
  // Kyprou: the next frame is aligned to the aligned sub-image. Content down
  // by 5 rows from there puts the crops 2 rows below where they started.
  s = vo.step(window(big, 45, 28, 120, 60));
  EXPECT_EQ(vo.lastDetail().vrot_vertical, 2);
  EXPECT_EQ(vo.lastDetail().vtrans_vertical, 2);
  EXPECT_EQ(vo.lastDetail().vrot_shift, 0);
  EXPECT_EQ(s.vtrans, 0.0);

  // "configured": the next frame is aligned to the previous frame's
  // sub-image at the configured rows, 3 rows below the aligned one, so the
  // same third frame moves the crops 5 rows down, and matches exactly again.
  o.vertical_reference = "configured";
  VisualOdometry fixed(o);
  fixed.step(window(big, 50, 30, 120, 60));
  fixed.step(window(big, 45, 33, 120, 60));
  EXPECT_EQ(fixed.lastDetail().vrot_vertical, -3);
  EXPECT_EQ(fixed.lastDetail().vrot_difference, 0.0);
  s = fixed.step(window(big, 45, 28, 120, 60));
  EXPECT_EQ(fixed.lastDetail().vrot_vertical, 5);
  EXPECT_EQ(fixed.lastDetail().vtrans_vertical, 5);
  EXPECT_EQ(fixed.lastDetail().vrot_shift, 0);
  EXPECT_EQ(fixed.lastDetail().vrot_difference, 0.0);
  EXPECT_EQ(s.vtrans, 0.0);
  o.vertical_reference = "aligned";

  // Without the alignment the same frames differ.
  o.vertical_align = false;
  VisualOdometry plain(o);
  plain.step(window(big, 50, 30, 120, 60));
  const OdometryStep p = plain.step(window(big, 45, 33, 120, 60));
  EXPECT_EQ(plain.lastDetail().vrot_vertical, 0);
  EXPECT_GT(p.vtrans, 0.5);  // 100 x a mean difference above 0.005
}

TEST(VerticalAlign, SearchStaysWithinItsRangeAndTheImage) {
  const cv::Mat big = texture(100, 100, 12);
  VisualOdometryOptions o;
  o.vrot_image_y_min = 0;  // at the top edge: the crop cannot move up
  o.vrot_image_y_max = 20;
  o.vtrans_image_y_min = 15;
  o.vtrans_image_y_max = 35;
  o.vertical_align = true;
  o.vertical_search_px = 2;
  VisualOdometry vo(o);
  vo.step(window(big, 10, 40, 80, 40));
  vo.step(window(big, 10, 44, 80, 40));  // content up by 4: the crops would move up 4
  EXPECT_GE(vo.lastDetail().vtrans_vertical, -2);
  EXPECT_GE(vo.lastDetail().vrot_vertical, 0);  // at the top edge
  vo.step(window(big, 10, 36, 80, 40));         // content down by 8: the crops would move down
  EXPECT_LE(vo.lastDetail().vtrans_vertical, 2);
  EXPECT_LE(vo.lastDetail().vrot_vertical, 2);
  EXPECT_GE(vo.lastDetail().vrot_vertical, 0);
  // Uniform rows match at every shift: no move is preferred to none.
  VisualOdometry flat(o);
  flat.step(cv::Mat1b(40, 80, uint8_t{90}));
  flat.step(cv::Mat1b(40, 80, uint8_t{90}));
  EXPECT_EQ(flat.lastDetail().vtrans_vertical, 0);
}

// The config error f throws; "no error" when it throws none.
std::string configError(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kConfig) << e.what();
    return e.what();
  }
  return "no error";
}

TEST(VisualOdometryOptions, DefaultsAndKeysAreOpenRatSlams) {
  const VisualOdometryOptions o;
  EXPECT_EQ(o.camera_fov_deg, 50.0);
  EXPECT_EQ(o.camera_hz, 10.0);
  EXPECT_EQ(o.vtrans_scaling, 100.0);
  EXPECT_EQ(o.vtrans_max, 20.0);
  EXPECT_EQ(o.vrot_max_shift, 40);
  EXPECT_FALSE(o.vertical_align);
  EXPECT_EQ(o.vertical_reference, "aligned");
  EXPECT_EQ(o.horizontal_deadband_px, 0);
  const Json j = optionsToJson(o);
  for (const char* key : {"vtrans_image_x_min",
                          "vtrans_image_x_max",
                          "vtrans_image_y_min",
                          "vtrans_image_y_max",
                          "vrot_image_x_min",
                          "vrot_image_x_max",
                          "vrot_image_y_min",
                          "vrot_image_y_max",
                          "camera_fov_deg",
                          "camera_hz",
                          "vtrans_scaling",
                          "vtrans_max"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  // OpenRatSLAM's St Lucia section reads as it is.
  const Json stlucia = {{"vtrans_image_x_min", 195},
                        {"vtrans_image_x_max", 475},
                        {"vtrans_image_y_min", 270},
                        {"vtrans_image_y_max", 430},
                        {"vrot_image_x_min", 195},
                        {"vrot_image_x_max", 475},
                        {"vrot_image_y_min", 75},
                        {"vrot_image_y_max", 240},
                        {"camera_fov_deg", 53},
                        {"camera_hz", 10},
                        {"vtrans_scaling", 1000},
                        {"vtrans_max", 20}};
  const auto s = optionsFromJson<VisualOdometryOptions>(stlucia, "stlucia");
  EXPECT_EQ(s.vtransBox({640, 480}, "x"), cv::Rect(195, 270, 280, 160));
  EXPECT_EQ(s.vrotBox({640, 480}, "x"), cv::Rect(195, 75, 280, 165));
  EXPECT_EQ(o.vtransBox({64, 48}, "x"), cv::Rect(0, 0, 64, 48));  // -1: the image edge
}

TEST(VisualOdometryOptions, BadValuesAreConfigErrorsNamingTheKey) {
  auto from = [](const Json& j) {
    return configError([&] { optionsFromJson<VisualOdometryOptions>(j, "vo"); });
  };
  EXPECT_NE(from({{"vrot_image_x_min", -1}}).find("'vrot_image_x_min'"), std::string::npos);
  EXPECT_NE(from({{"vtrans_image_y_max", -2}}).find("'vtrans_image_y_max'"), std::string::npos);
  EXPECT_NE(
      from({{"vtrans_image_x_min", 10}, {"vtrans_image_x_max", 10}}).find("'vtrans_image_x_max'"),
      std::string::npos);
  EXPECT_NE(from({{"camera_hz", 0}}).find("'camera_hz'"), std::string::npos);
  EXPECT_NE(from({{"camera_fov_deg", 0}}).find("'camera_fov_deg'"), std::string::npos);
  EXPECT_NE(from({{"vrot_max_shift", 0}}).find("'vrot_max_shift'"), std::string::npos);
  EXPECT_NE(from({{"vtrans_scaling", -1}}).find("'vtrans_scaling'"), std::string::npos);
  EXPECT_NE(from({{"horizontal_deadband_px", -1}}).find("'horizontal_deadband_px'"),
            std::string::npos);
  EXPECT_NE(from({{"vertical_search_px", -1}}).find("'vertical_search_px'"), std::string::npos);
  EXPECT_NE(from({{"vtrans_x_min", 3}}).find("unknown key 'vtrans_x_min'"), std::string::npos);
  EXPECT_NE(from({{"vertical_reference", "previous"}}).find("'vertical_reference'"),
            std::string::npos);
  EXPECT_EQ(from({{"vtrans_image_x_max", -1}, {"vertical_align", true}}), "no error");
}

TEST(VisualOdometryOptions, CropOutsideTheImageIsAnErrorNamingKeyAndSize) {
  VisualOdometryOptions o;
  o.vrot_image_x_max = 700;
  VisualOdometry vo(o, "odometry");
  const std::string m = configError([&] { vo.step(cv::Mat1b(480, 640, uint8_t{0})); });
  EXPECT_NE(m.find("odometry: key 'vrot_image_x_max' = 700"), std::string::npos) << m;
  EXPECT_NE(m.find("640x480"), std::string::npos) << m;
  EXPECT_EQ(m.find('\n'), std::string::npos);
  EXPECT_EQ(vo.frames(), 0u);
  o = {};
  o.vtrans_image_y_min = 480;
  EXPECT_NE(configError([&] {
              VisualOdometry(o).checkImageSize({640, 480});
            }).find("'vtrans_image_y_min' = 480"),
            std::string::npos);
  o = {};
  o.vtrans_image_x_min = 610;  // 30 columns, fewer than the 40 offsets searched
  EXPECT_NE(configError([&] {
              VisualOdometry(o).checkImageSize({640, 480});
            }).find("'vrot_max_shift' = 40"),
            std::string::npos);
  o.vrot_max_shift = 30;
  EXPECT_EQ(configError([&] { VisualOdometry(o).checkImageSize({640, 480}); }), "no error");
}

TEST(VisualOdometry, LaterFramesOfAnotherSizeOrTypeAreInputErrors) {
  VisualOdometry vo(VisualOdometryOptions{}, "odometry");
  vo.step(cv::Mat1b(48, 64, uint8_t{0}));
  for (const cv::Mat& bad : {cv::Mat(cv::Mat1b(48, 65, uint8_t{0})),
                             cv::Mat(cv::Mat3b(48, 64)),
                             cv::Mat(cv::Mat1w(48, 64, uint16_t{0})),
                             cv::Mat()}) {
    try {
      vo.step(bad);
      ADD_FAILURE() << "no error";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::kInput);
      EXPECT_NE(std::string(e.what()).find("odometry: frame 1"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(VisualOdometry(VisualOdometryOptions{}).step(cv::Mat(48, 64, CV_8UC4)), Error);
}

}  // namespace
}  // namespace ratvision::odometry
