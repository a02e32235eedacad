#include "descriptors/ft_profile.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <vector>

#include "common/error.h"
#include "descriptors/descriptor.h"
#include "descriptors/preprocess.h"
#include "descriptors/presets.h"

namespace ratvision::descriptors {
namespace {

// sRGB -> CIE L* by the textbook formulas (IEC 61966-2-1 gamma, CIE 1976).
double lStar(double srgb) {
  const double lin = srgb <= 0.04045 ? srgb / 12.92 : std::pow((srgb + 0.055) / 1.055, 2.4);
  return lin > 0.008856 ? 116.0 * std::cbrt(lin) - 16.0 : 903.3 * lin;
}

cv::Mat3b uniform(int rows, int cols, cv::Vec3b bgr) { return cv::Mat3b(rows, cols, bgr); }

// A filled disc drawn by hand (no imgproc needed).
cv::Mat3b disc(cv::Size size, cv::Vec3b background, cv::Vec3b colour, cv::Point2d c, double r) {
  cv::Mat3b m = uniform(size.height, size.width, background);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x)
      if ((x - c.x) * (x - c.x) + (y - c.y) * (y - c.y) <= r * r) m(y, x) = colour;
  return m;
}

FtProfileOptions profileOptions(int x_cells, int y_cells = 1) {
  FtProfileOptions o;
  o.profile.template_x_size = x_cells;
  o.profile.template_y_size = y_cells;
  o.profile.vt_normalisation = 0;
  o.profile.vt_shift_match = 0;
  return o;
}

std::string errorOf(const Json& options) {
  try {
    Descriptor::create("ft_profile", options);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kConfig);
    return e.what();
  }
  ADD_FAILURE() << "no error for " << options.dump();
  return "";
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// ---- A plain reference: the test's own Lab conversion and convolutions. ----

// A 3-channel double image, row-major.
struct RefImage {
  int rows = 0, cols = 0;
  std::vector<cv::Vec3d> px;
  cv::Vec3d& at(int y, int x) { return px[static_cast<size_t>(y * cols + x)]; }
  const cv::Vec3d& at(int y, int x) const { return px[static_cast<size_t>(y * cols + x)]; }
};

RefImage fromBgr8(const cv::Mat3b& m) {
  RefImage r{m.rows, m.cols, std::vector<cv::Vec3d>(m.total())};
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x)
      for (int c = 0; c < 3; ++c) r.at(y, x)[c] = m(y, x)[c] / 255.0;
  return r;
}

// sRGB (B, G, R in [0, 1]) -> CIE L*a*b*, D65, by the formulas of OpenCV's
// cvtColor documentation: sRGB gamma, its RGB -> XYZ matrix and white point,
// L = 116 Y^(1/3) - 16 (903.3 Y for Y <= 0.008856), a = 500 (f(X) - f(Y)),
// b = 200 (f(Y) - f(Z)), f(t) = t^(1/3) (7.787 t + 16/116 for t <= 0.008856).
cv::Vec3d labOf(const cv::Vec3d& bgr) {
  auto lin = [](double c) { return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4); };
  const double b = lin(bgr[0]), g = lin(bgr[1]), r = lin(bgr[2]);
  const double X = (0.412453 * r + 0.357580 * g + 0.180423 * b) / 0.950456;
  const double Y = 0.212671 * r + 0.715160 * g + 0.072169 * b;
  const double Z = (0.019334 * r + 0.119193 * g + 0.950227 * b) / 1.088754;
  auto f = [](double t) { return t > 0.008856 ? std::cbrt(t) : 7.787 * t + 16.0 / 116.0; };
  const double L = Y > 0.008856 ? 116.0 * std::cbrt(Y) - 16.0 : 903.3 * Y;
  return {L, 500.0 * (f(X) - f(Y)), 200.0 * (f(Y) - f(Z))};
}

RefImage toLab(const RefImage& bgr) {
  RefImage r = bgr;
  for (auto& p : r.px) p = labOf(p);
  return r;
}

cv::Vec3d meanOf(const RefImage& m) {
  cv::Vec3d s(0, 0, 0);
  for (const auto& p : m.px) s += p;
  return s / static_cast<double>(m.px.size());
}

// Reflect about the edge pixel (..., 2, 1 | 0, 1, 2, ...), repeatedly for
// kernels longer than the image.
int reflect101(int i, int n) {
  if (n == 1) return 0;
  while (i < 0 || i >= n) i = i < 0 ? -i : 2 * n - 2 - i;
  return i;
}

// The separable convolution with the symmetric kernel k along x, then y.
RefImage convolve(const RefImage& in, const std::vector<double>& k) {
  const int R = static_cast<int>(k.size()) / 2;
  RefImage tmp = in, out = in;
  for (int y = 0; y < in.rows; ++y)
    for (int x = 0; x < in.cols; ++x) {
      cv::Vec3d s(0, 0, 0);
      for (int d = -R; d <= R; ++d)
        s += k[static_cast<size_t>(d + R)] * in.at(y, reflect101(x + d, in.cols));
      tmp.at(y, x) = s;
    }
  for (int y = 0; y < in.rows; ++y)
    for (int x = 0; x < in.cols; ++x) {
      cv::Vec3d s(0, 0, 0);
      for (int d = -R; d <= R; ++d)
        s += k[static_cast<size_t>(d + R)] * tmp.at(reflect101(y + d, in.rows), x);
      out.at(y, x) = s;
    }
  return out;
}

// A sampled Gaussian over +-4 sigma (the extent cv::GaussianBlur gives float
// images: size round(8 sigma + 1), made odd), normalised to sum one.
std::vector<double> gaussianKernel(double sigma) {
  const int size = static_cast<int>(std::lround(8 * sigma + 1)) | 1;
  const int R = size / 2;
  std::vector<double> k;
  double sum = 0;
  for (int d = -R; d <= R; ++d) {
    k.push_back(std::exp(-d * d / (2 * sigma * sigma)));
    sum += k.back();
  }
  for (double& v : k) v /= sum;
  return k;
}

TEST(FtLab, OpenCvFloatLabAgreesWithThePlainFormulas) {
  // Colours across the gamut, including dark ones on the linear segments.
  cv::Mat3b m(4, 6);
  std::mt19937 rng(11);
  for (auto& p : m)
    p = cv::Vec3b(static_cast<uint8_t>(rng() % 256),
                  static_cast<uint8_t>(rng() % 256),
                  static_cast<uint8_t>(rng() % 256));
  m(0, 0) = {3, 5, 2};
  m(0, 1) = {0, 0, 9};
  const cv::Mat3f lab = labImage(m);
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x) {
      const cv::Vec3d want = labOf(cv::Vec3d(m(y, x)[0], m(y, x)[1], m(y, x)[2]) / 255.0);
      // OpenCV interpolates a 33^3 table for sRGB float input: within 0.6
      // Lab units of the formulas (0.53 worst seen over 65536 colours).
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(lab(y, x)[c], want[c], 0.6) << y << " " << x << " " << c;
    }
  // The formulas themselves against the known Lab of sRGB red, (53.2408, 80.0925, 67.2032).
  const cv::Vec3d red = labOf({0, 0, 1});
  EXPECT_NEAR(red[0], 53.2408, 0.01);
  EXPECT_NEAR(red[1], 80.0925, 0.01);
  EXPECT_NEAR(red[2], 67.2032, 0.01);
}

TEST(FtLab, OpenCvFloatLabIsGammaLinearisedSrgbD65) {
  // Known CIE Lab (D65) of the sRGB primaries and white.
  cv::Mat3b m(2, 2);
  m(0, 0) = {0, 0, 255};      // red
  m(0, 1) = {0, 255, 0};      // green
  m(1, 0) = {255, 0, 0};      // blue
  m(1, 1) = {255, 255, 255};  // white
  const cv::Vec3d known[4] = {{53.2408, 80.0925, 67.2032},
                              {87.7347, -86.1827, 83.1793},
                              {32.2970, 79.1875, -107.8602},
                              {100.0, 0.0, 0.0}};
  const cv::Mat3f lab = labImage(m);
  for (int i = 0; i < 4; ++i)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(lab(i / 2, i % 2)[c], known[i][c], 0.02) << i << " " << c;

  // Grey: a = b = 0 and L from the sRGB gamma; without the gamma L* of
  // 128/255 would be 76.2, not 53.6.
  cv::Mat1b g(1, 1, uint8_t{128});
  const cv::Mat3f gl = labImage(g);
  EXPECT_NEAR(gl(0, 0)[0], lStar(128 / 255.0), 0.02);
  EXPECT_NEAR(lStar(128 / 255.0), 53.585, 0.005);
  EXPECT_NEAR(gl(0, 0)[1], 0.0, 1e-3);
  EXPECT_NEAR(gl(0, 0)[2], 0.0, 1e-3);

  // The mean and the distances, by hand from the table.
  const cv::Vec3d mean = meanLab(lab);
  const cv::Vec3d hand_mean((53.2408 + 87.7347 + 32.2970 + 100.0) / 4,   // 68.3181
                            (80.0925 - 86.1827 + 79.1875 + 0.0) / 4,     // 18.2743
                            (67.2032 + 83.1793 - 107.8602 + 0.0) / 4);  // 10.6306
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(mean[c], hand_mean[c], 0.02);
  const cv::Mat1f dist = labDistance(lab, hand_mean);
  // red: sqrt(15.0773^2 + 61.8182^2 + 56.5726^2) = 85.14
  EXPECT_NEAR(dist(0, 0), 85.14, 0.05);
  // white: sqrt(31.6819^2 + 18.2743^2 + 10.6306^2) = 38.09
  EXPECT_NEAR(dist(1, 1), 38.09, 0.05);
}

TEST(FtSaliency, TwoByTwoByHand) {
  cv::Mat3b m(2, 2);
  m(0, 0) = {0, 0, 255};
  m(0, 1) = {0, 255, 0};
  m(1, 0) = {255, 0, 0};
  m(1, 1) = {255, 255, 255};
  FtProfileOptions o = profileOptions(1);
  // With reflected borders the 5-tap binomial on 2 pixels weighs both 8/16:
  // every smoothed pixel is the image mean, so in Lab the saliency is 0.
  const cv::Mat1f s_lab = ftSaliency(m, o);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(s_lab(i / 2, i % 2), 0.0, 1e-3);
  // Smoothing in sRGB gives the grey (0.5, 0.5, 0.5), L* = 53.389, against the
  // Lab mean (68.3181, 18.2743, 10.6306): sqrt(14.929^2 + 18.274^2 + 10.631^2).
  o.smooth_space = "rgb";
  const cv::Mat1f s_rgb = ftSaliency(m, o);
  const double hand = std::sqrt(std::pow(68.3181 - lStar(0.5), 2) + 18.2743 * 18.2743 + 10.6306 * 10.6306);
  EXPECT_NEAR(hand, 25.88, 0.01);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(s_rgb(i / 2, i % 2), hand, 0.05);
}

TEST(FtSaliency, DiscIsSalientAndTheProfilePeaksOnIt) {
  // Centred between pixels 99 and 100, so cells 9 and 10 are mirror images.
  const cv::Point2d centre(99.5, 59.5);
  const double r = 15;
  const cv::Mat3b img = disc({160, 120}, {128, 128, 128}, {40, 40, 220}, centre, r);
  for (const char* space : {"lab", "rgb"}) {
    FtProfileOptions o = profileOptions(16);  // 10 pixels per cell
    o.smooth_space = space;
    const FtProfile d(o);
    const cv::Mat1f s = d.saliencyMap(img);
    ASSERT_EQ(s.size(), img.size());
    double in = 0, out = 0;
    int n_in = 0, n_out = 0;
    for (int y = 0; y < s.rows; ++y)
      for (int x = 0; x < s.cols; ++x) {
        const double d2 = (x - centre.x) * (x - centre.x) + (y - centre.y) * (y - centre.y);
        if (d2 <= (r - 3) * (r - 3)) in += s(y, x), ++n_in;
        if (d2 >= (r + 3) * (r + 3)) out += s(y, x), ++n_out;
      }
    cv::Point hi;
    cv::minMaxLoc(s, nullptr, nullptr, nullptr, &hi);
    EXPECT_LE(std::hypot(hi.x - centre.x, hi.y - centre.y), r) << space;
    EXPECT_GT(in / n_in, 10 * out / n_out) << space;

    const DenseDescriptor p = d.computeDense(img);
    ASSERT_EQ(p.values.size(), 16u);
    const auto peak = std::max_element(p.values.begin(), p.values.end()) - p.values.begin();
    EXPECT_TRUE(peak == 9 || peak == 10) << space << " peak at " << peak;  // x 90..110
    EXPECT_NEAR(p.values[9], p.values[10], 1e-3);                          // symmetric about x = 100
    for (int cx = 0; cx <= 6; ++cx) EXPECT_LT(p.values[cx], p.values[peak] / 4) << cx;
    for (double v : p.values) EXPECT_TRUE(v >= 0.0 && v <= 1.0);
  }
}

TEST(FtSaliency, GreyImageIsTreatedAsEqualChannels) {
  cv::Mat1b g(60, 80);
  for (int y = 0; y < g.rows; ++y)
    for (int x = 0; x < g.cols; ++x) g(y, x) = static_cast<uint8_t>((x * 3 + y * y) % 256);
  cv::Mat3b c;
  cv::merge(std::vector<cv::Mat>{g, g, g}, c);
  const FtProfile d(profileOptions(20, 3));
  const DenseDescriptor a = d.computeDense(g), b = d.computeDense(c);
  ASSERT_EQ(a.values.size(), b.values.size());
  for (size_t i = 0; i < a.values.size(); ++i) EXPECT_DOUBLE_EQ(a.values[i], b.values[i]);
  EXPECT_GT(*std::max_element(a.values.begin(), a.values.end()), 0.01);
}

TEST(FtSaliency, UniformImageHasZeroSaliencyInBothBands) {
  const cv::Mat3b img = uniform(48, 64, {30, 120, 200});
  FtProfileOptions o = profileOptions(8);
  for (const char* band : {"mean", "dog"})
    for (const char* space : {"lab", "rgb"}) {
      o.saliency_band = band;
      o.smooth_space = space;
      const cv::Mat1f s = ftSaliency(img, o);
      double hi = 0;
      cv::minMaxLoc(s, nullptr, &hi);
      EXPECT_LT(hi, 1e-3) << band << " " << space;
    }
}

TEST(FtSaliency, MeanBandAgreesWithAPlainReferenceAtEveryPixel) {
  // Achanta's map |mean Lab - B * Lab| (smoothing in Lab) and |mean Lab -
  // Lab(B * sRGB)| (smoothing in sRGB), B the 5x5 binomial, by the test's own
  // Lab conversion and convolution loops.
  // Colour noise on the background reaches the borders, so the border rule
  // (reflection about the edge pixel) shows.
  cv::Mat3b img = disc({40, 30}, {200, 180, 60}, {30, 60, 230}, {24.3, 13.7}, 7);
  std::mt19937 rng(12);
  for (auto& p : img)
    if (p == cv::Vec3b(200, 180, 60))
      for (int c = 0; c < 3; ++c)
        p[c] = static_cast<uint8_t>(p[c] + static_cast<int>(rng() % 51) - 25);
  const RefImage srgb = fromBgr8(img);
  const RefImage lab = toLab(srgb);
  const cv::Vec3d mean = meanOf(lab);
  const std::vector<double> binomial = {1 / 16.0, 4 / 16.0, 6 / 16.0, 4 / 16.0, 1 / 16.0};
  for (const char* space : {"lab", "rgb"}) {
    FtProfileOptions o = profileOptions(4);
    o.smooth_space = space;
    const RefImage smoothed =
        std::string(space) == "lab" ? convolve(lab, binomial) : toLab(convolve(srgb, binomial));
    const cv::Mat1f s = ftSaliency(img, o);
    ASSERT_EQ(s.size(), img.size());
    double max_err = 0, hi = 0;
    for (int y = 0; y < s.rows; ++y)
      for (int x = 0; x < s.cols; ++x) {
        const double want = cv::norm(smoothed.at(y, x) - mean);
        max_err = std::max(max_err, std::abs(s(y, x) - want));
        hi = std::max(hi, want);
      }
    EXPECT_LT(max_err, 0.4)
        << space;  // Lab units (0.18 seen): OpenCV's float Lab is a table fit (FtLab above)
    EXPECT_GT(hi, 50.0) << space;  // the disc stands out: the comparison is not of zeros
  }
}

TEST(FtSaliency, DogAgreesWithAPlainReferenceAtEveryPixel) {
  // |G_1 * Lab - G_2 * Lab| by the test's own Gaussian loops, at the full
  // resolution and on a map reduced by 2, where the sigmas (input pixels)
  // halve. The image is made of 2x2 blocks so the reduction is exact.
  cv::Mat3b img(64, 96);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 96; ++x) {
      const int by = y / 2, bx = x / 2;
      const bool in = (bx - 30) * (bx - 30) + (by - 14) * (by - 14) <= 36;
      img(y, x) =
          in ? cv::Vec3b(0, 160, 0)
             : cv::Vec3b(static_cast<uint8_t>(150 + bx), 200, static_cast<uint8_t>(200 - by));
    }
  FtProfileOptions o = profileOptions(8);
  o.saliency_band = "dog";
  o.dog_sigma_1 = 1.5;
  o.dog_sigma_2 = 6.0;
  for (double scale : {1.0, 0.5}) {
    o.saliency_scale = scale;
    cv::Mat3b small(static_cast<int>(64 * scale), static_cast<int>(96 * scale));
    for (int y = 0; y < small.rows; ++y)
      for (int x = 0; x < small.cols; ++x)
        small(y, x) = img(static_cast<int>(y / scale), static_cast<int>(x / scale));
    const RefImage lab = toLab(fromBgr8(small));
    const RefImage g1 = convolve(lab, gaussianKernel(1.5 * scale)),
                   g2 = convolve(lab, gaussianKernel(6.0 * scale));
    const cv::Mat1f s = ftSaliency(img, o);
    ASSERT_EQ(s.size(), small.size()) << scale;
    double max_err = 0;
    for (int y = 0; y < s.rows; ++y)
      for (int x = 0; x < s.cols; ++x)
        max_err = std::max(max_err, std::abs(s(y, x) - cv::norm(g1.at(y, x) - g2.at(y, x))));
    EXPECT_LT(max_err, 0.1)
        << scale;  // Lab units (0.013 seen); the table's error mostly cancels in the difference
    // The band-pass responds at the disc (centre x 61, y 29, radius 12), not
    // far from it.
    const auto at = [&](int y, int x) {
      return s(static_cast<int>(y * scale), static_cast<int>(x * scale));
    };
    EXPECT_GT(at(29, 61), 10 * at(50, 10) + 1.0) << scale;
  }
}

TEST(FtProfile, ReducedResolutionGivesNearlyTheSameProfile) {
  // A smooth colour image: two wide colour blobs on a horizontal gradient.
  cv::Mat3b img(480, 640);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const double b1 = std::exp(-(std::pow(x - 180, 2) + std::pow(y - 200, 2)) / (2 * 60.0 * 60.0));
      const double b2 = std::exp(-(std::pow(x - 470, 2) + std::pow(y - 300, 2)) / (2 * 45.0 * 45.0));
      img(y, x) = cv::Vec3b(cv::saturate_cast<uint8_t>(60 + 150 * b2), cv::saturate_cast<uint8_t>(90 + 0.1 * x),
                            cv::saturate_cast<uint8_t>(70 + 170 * b1));
    }
  FtProfileOptions o = profileOptions(64);
  const DenseDescriptor full = FtProfile(o).computeDense(img);
  const double peak = *std::max_element(full.values.begin(), full.values.end());
  ASSERT_GT(peak, 0.1);
  for (double scale : {0.5, 0.25}) {
    o.saliency_scale = scale;
    const DenseDescriptor small = FtProfile(o).computeDense(img);
    double max_diff = 0;
    for (size_t i = 0; i < full.values.size(); ++i)
      max_diff = std::max(max_diff, std::abs(full.values[i] - small.values[i]));
    EXPECT_LT(max_diff, 0.01 * peak) << scale;
  }
}

TEST(FtProfile, FactoryOptionsAndComparison) {
  auto d = Descriptor::create("ft_profile", Json::object());
  EXPECT_EQ(d->name(), "ft_profile");
  const Json o = d->options();
  EXPECT_EQ(o["saliency_band"], "mean");
  EXPECT_EQ(o["saliency_scale"], 1.0);
  EXPECT_EQ(o["template_x_size"], 60);  // flat profile keys
  EXPECT_EQ(Descriptor::create("ft_profile", o)->options(), o);
  const ShiftedSad c = std::get<ShiftedSad>(d->comparison());
  EXPECT_EQ(c.cols, 60);
  EXPECT_DOUBLE_EQ(c.value_max, 1.0);
  EXPECT_DOUBLE_EQ(d->matchThreshold(), 0.085);

  const cv::Mat3b img = disc({160, 120}, {128, 128, 128}, {40, 40, 220}, {50, 60}, 20);
  const auto v = std::get<DenseDescriptor>(d->compute(img));
  EXPECT_EQ(v.rows, 10);
  EXPECT_EQ(v.cols, 60);
  for (double x : v.values) EXPECT_TRUE(x >= 0.0 && x <= 1.0);

  const auto stages = d->stages(img);
  ASSERT_EQ(stages.size(), 3u);
  EXPECT_EQ(stages[0].image.type(), CV_8UC1);
  EXPECT_EQ(stages[0].image.size(), img.size());
  double hi = 0;
  cv::minMaxLoc(stages[0].image, nullptr, &hi);
  EXPECT_EQ(hi, 255.0);
}

TEST(FtProfile, CellScaling) {
  // Cells of 20 x 40 pixels of the test's own saliency map, scaled three ways.
  const cv::Mat3b img = disc({80, 40}, {128, 128, 128}, {40, 40, 220}, {40, 20}, 12);
  const RefImage lab = toLab(fromBgr8(img));
  const cv::Vec3d mean = meanOf(lab);
  const RefImage smoothed = convolve(lab, {1 / 16.0, 4 / 16.0, 6 / 16.0, 4 / 16.0, 1 / 16.0});
  double ref[4] = {0, 0, 0, 0}, hi = 0;
  for (int y = 0; y < 40; ++y)
    for (int x = 0; x < 80; ++x) {
      const double s = cv::norm(smoothed.at(y, x) - mean);
      ref[x / 20] += s / (20 * 40);
      hi = std::max(hi, s);
    }
  ASSERT_GT(ref[1],
            10.0);  // the disc (x 28..52) fills cells 1 and 2 with saliency above 10 Lab units
  FtProfileOptions o = profileOptions(4);
  const auto a = FtProfile(o).computeDense(img).values;  // "lab": S / 100
  ASSERT_EQ(a.size(), 4u);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(a[i], ref[i] / 100.0, 0.002) << i;  // 0.2 Lab units
  o.saliency_lab_scale = 10.0;  // cells above 10 Lab units clip to 1
  const auto b = FtProfile(o).computeDense(img).values;
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(b[i], std::min(1.0, ref[i] / 10.0), 0.02) << i;
  EXPECT_DOUBLE_EQ(b[1], 1.0);
  o.saliency_normalisation = "max";  // S / the map's maximum
  const auto c = FtProfile(o).computeDense(img).values;
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(c[i], ref[i] / hi, 0.005) << i;
}

TEST(FtProfile, MapSizeFollowsTheScaleAndTheWidthLimit) {
  FtProfileOptions o = profileOptions(60, 10);
  EXPECT_EQ(o.mapSize({640, 480}, "t"), cv::Size(640, 480));
  o.saliency_scale = 0.5;
  EXPECT_EQ(o.mapSize({640, 480}, "t"), cv::Size(320, 240));
  o.saliency_max_width = 400;  // 320 is within the limit
  EXPECT_EQ(o.mapSize({640, 480}, "t"), cv::Size(320, 240));
  o.saliency_max_width = 200;  // the limit binds, aspect kept: 480 * 200 / 640 = 150
  EXPECT_EQ(o.mapSize({640, 480}, "t"), cv::Size(200, 150));
  o.saliency_scale = 1.0;
  o.saliency_max_width = 640;  // exactly the width: unchanged
  EXPECT_EQ(o.mapSize({640, 480}, "t"), cv::Size(640, 480));
  o.saliency_max_width = 639;  // one less: 480 * 639 / 640 = 479.25
  EXPECT_EQ(o.mapSize({640, 480}, "t"), cv::Size(639, 479));
  o.saliency_max_width = 160;
  EXPECT_EQ(o.mapSize({640, 480}, "t"), cv::Size(160, 120));
  // The map must hold the grid: 60 x 10 cells need 60 x 10 pixels.
  o.saliency_max_width = 0;
  o.saliency_scale = 0.25;
  EXPECT_EQ(o.mapSize({240, 40}, "t"), cv::Size(60, 10));
  EXPECT_THROW(o.mapSize({236, 40}, "t"), Error);  // 59 x 10
  EXPECT_THROW(o.mapSize({240, 36}, "t"), Error);  // 60 x 9
}

TEST(FtProfile, OptionsOutOfRangeNameTheKeyAndRange) {
  std::string e = errorOf({{"dog_sigma_1", 0.0}});
  EXPECT_TRUE(contains(e, "'dog_sigma_1'") && contains(e, "(0, 1000)")) << e;
  e = errorOf({{"dog_sigma_1", 4.0}, {"dog_sigma_2", 4.0}});
  EXPECT_TRUE(contains(e, "'dog_sigma_2'") && contains(e, "(dog_sigma_1 = 4.0, 1000]")) << e;
  e = errorOf({{"dog_sigma_2", -1.0}});
  EXPECT_TRUE(contains(e, "'dog_sigma_2'")) << e;
  for (double s : {0.0, -0.5, 1.5}) {
    e = errorOf({{"saliency_scale", s}});
    EXPECT_TRUE(contains(e, "'saliency_scale'") && contains(e, "(0, 1]")) << e;
  }
  e = errorOf({{"saliency_lab_scale", 0.0}});
  EXPECT_TRUE(contains(e, "'saliency_lab_scale'") && contains(e, "(0, inf)")) << e;
  e = errorOf({{"saliency_band", "fft"}});
  EXPECT_TRUE(contains(e, "'saliency_band'") && contains(e, "\"mean\", \"dog\"")) << e;
  e = errorOf({{"smooth_space", "xyz"}});
  EXPECT_TRUE(contains(e, "'smooth_space'") && contains(e, "\"lab\", \"rgb\"")) << e;
  e = errorOf({{"saliency_normalisation", "sum"}});
  EXPECT_TRUE(contains(e, "'saliency_normalisation'")) << e;
  e = errorOf({{"template_x_size", 0}});
  EXPECT_TRUE(contains(e, "'template_x_size'") && contains(e, "[1, 4096]")) << e;
  e = errorOf({{"saliency_sigma", 1.0}});
  EXPECT_TRUE(contains(e, "unknown key 'saliency_sigma'") && contains(e, "saliency_scale")) << e;
}

TEST(FtProfile, ImageChecks) {
  // 60 cells need a map at least 60 wide: 0.25 of 160 is 40.
  auto d = Descriptor::create("ft_profile", {{"saliency_scale", 0.25}});
  try {
    d->checkImageSize({160, 120});
    FAIL();
  } catch (const Error& e) {
    EXPECT_TRUE(contains(e.what(), "'saliency_scale'")) << e.what();
  }
  EXPECT_NO_THROW(d->checkImageSize({640, 480}));
  auto full = Descriptor::create("ft_profile", Json::object());
  try {
    full->compute(cv::Mat(120, 160, CV_32FC3, cv::Scalar::all(0.5)));
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInput);
  }
  EXPECT_THROW(full->compute(cv::Mat(120, 160, CV_8UC4, cv::Scalar::all(9))), Error);
  EXPECT_THROW(full->compute(cv::Mat()), Error);
}

TEST(AreaMeans, HandComputed) {
  // [0 3 6] into two cells of 1.5 pixels: (0 + 0.5 * 3) / 1.5 and (0.5 * 3 + 6) / 1.5.
  cv::Mat1f m = (cv::Mat1f(1, 3) << 0.f, 3.f, 6.f);
  const auto c = areaMeans(m, 2, 1);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_DOUBLE_EQ(c[0], 1.0);
  EXPECT_DOUBLE_EQ(c[1], 5.0);
}

TEST(AreaMeans, MatchesBlockMeansOfTheUpsampledMap) {
  // Plain reference: repeat each pixel y_cells x x_cells times; every cell is
  // then a block of exactly rows x cols sub-pixels.
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.f, 50.f);
  for (auto [rows, cols, yc, xc] : {std::array<int, 4>{7, 13, 3, 5}, {10, 60, 2, 60}, {9, 9, 4, 2}}) {
    cv::Mat1f m(rows, cols);
    for (auto& v : m) v = u(rng);
    const auto got = areaMeans(m, xc, yc);
    for (int cy = 0; cy < yc; ++cy)
      for (int cx = 0; cx < xc; ++cx) {
        double sum = 0;
        for (int sy = cy * rows; sy < (cy + 1) * rows; ++sy)
          for (int sx = cx * cols; sx < (cx + 1) * cols; ++sx) sum += m(sy / yc, sx / xc);
        EXPECT_NEAR(got[static_cast<size_t>(cy) * xc + cx], sum / (rows * cols), 1e-9);
      }
  }
}

TEST(FtProfile, Yu2020Preset) {
  const Preset& p = findPreset("yu2020_ft_profile");
  EXPECT_EQ(p.descriptor, "ft_profile");
  auto d = Descriptor::create(p.descriptor, p.options);
  EXPECT_EQ(d->options()["template_y_size"], 1);
  EXPECT_EQ(d->options()["saliency_band"], "mean");
  EXPECT_FALSE(p.source.empty());
}

}  // namespace
}  // namespace ratvision::descriptors
