#include "descriptors/gabor_grid.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <random>
#include <utility>

#include "common/error.h"
#include "datasets/sequence.h"
#include "descriptors/descriptor.h"
#include "descriptors/presets.h"
#include "tests/support/shared_data.h"
#include "tests/support/colour_frames.h"

namespace ratvision::descriptors {
namespace {

cv::Mat randomImage(cv::Size size, int channels, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> u(0, 255);
  cv::Mat m(size, CV_8UC(channels));
  for (size_t i = 0; i < m.total() * channels; ++i) m.data[i] = static_cast<uint8_t>(u(rng));
  return m;
}

// Stripes of period `period` pixels; vertical: intensity varies along x.
cv::Mat stripes(cv::Size size, int period, bool vertical) {
  cv::Mat1b m(size);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x)
      m(y, x) = ((vertical ? x : y) % period) < period / 2 ? 40 : 220;
  return m;
}

double layerSum(const DenseDescriptor& d, const GridLayout& g, int layer) {
  double s = 0;
  for (int i = 0; i < g.rows * g.cols; ++i)
    s += d.values[static_cast<size_t>(layer * g.rows * g.cols + i)];
  return s;
}

GaborGrid make(const Json& j = Json::object()) {
  return GaborGrid(optionsFromJson<GaborGridOptions>(j, "gabor_grid"));
}

TEST(GaborGrid, PublishedDefaultsGive108Units) {
  const GaborGrid g = make();
  const DenseDescriptor d = g.computeDense(randomImage({640, 480}, 3, 1));
  EXPECT_EQ(d.values.size(), 108u);
  EXPECT_EQ(d.rows, 12);  // 2 layers of 6 rows
  EXPECT_EQ(d.cols, 9);
  const GridLayout& l = g.layout();
  EXPECT_EQ(l.layers, 2);
  EXPECT_EQ(l.rows, 6);
  EXPECT_EQ(l.cols, 9);
  // Valid region of the 11x11 kernel: x 5..58 (54 = 9 x 6), y 5..42 (38 =
  // 6 x 6 + 2): centres 7.5, 13.5, ..., 55.5 and 8.5, 14.5, ..., 38.5.
  EXPECT_EQ(l.margin, 5);
  EXPECT_DOUBLE_EQ(l.x0, 7.5);
  EXPECT_DOUBLE_EQ(l.y0, 8.5);
  EXPECT_DOUBLE_EQ(l.x0 + 8 * l.spacing, 55.5);
  EXPECT_DOUBLE_EQ(l.y0 + 5 * l.spacing, 38.5);
  for (double v : d.values) {
    EXPECT_GE(v, 0.0);
    EXPECT_LT(v, 1.0);
  }
  const auto c = std::get<ShiftedSad>(g.comparison());
  EXPECT_EQ(c.shift, 0);
  EXPECT_TRUE(c.total);
  EXPECT_FALSE(c.mean_gate);
  EXPECT_DOUBLE_EQ(c.value_max, 1.0);
  EXPECT_EQ(c.rows * c.cols, 108);
  EXPECT_DOUBLE_EQ(g.matchThreshold(), 20.0);
  EXPECT_EQ(g.learningRules().expectation_window, 4);
  EXPECT_DOUBLE_EQ(g.activationEpsilon(), 1.0);
}

TEST(GaborGrid, CreatedByNameAndFromThePreset) {
  auto d = Descriptor::create("gabor_grid", Json::object());
  EXPECT_EQ(d->name(), "gabor_grid");
  const Preset& p = findPreset("prasser2004_gabor");
  EXPECT_EQ(p.descriptor, "gabor_grid");
  auto pd = Descriptor::create(p.descriptor, p.options);
  EXPECT_EQ(pd->options()["filter_size"], 11);
  EXPECT_EQ(pd->options()["gamma"], 0.3);
  EXPECT_EQ(pd->options()["delta"], 0.7);
  EXPECT_EQ(pd->options()["receptive_field"], 3.0);
  EXPECT_EQ(pd->options()["spacing"], 6);
  EXPECT_DOUBLE_EQ(pd->matchThreshold(), 20.0);
  EXPECT_EQ(pd->learningRules().expectation_window, 4);
  EXPECT_EQ(std::get<DenseDescriptor>(pd->compute(randomImage({64, 48}, 1, 2))).values.size(),
            108u);
}

TEST(GaborGrid, CompetitionHandValues) {
  // gamma 0.3, responses (0.5, -1.0) at one pixel: M = 1.
  EXPECT_NEAR(competition(0.5, 1.0, 0.3), 0.2 / 0.7, 1e-12);  // 0.285714...
  EXPECT_NEAR(competition(-1.0, 1.0, 0.3), 1.0, 1e-12);       // the winner keeps M
  EXPECT_DOUBLE_EQ(competition(0.2, 1.0, 0.3), 0.0);          // below gamma M: suppressed
  EXPECT_NEAR(competition(2.0, 4.0, 0.5), 0.0, 1e-12);        // exactly gamma M
  EXPECT_NEAR(competition(3.0, 4.0, 0.5), 2.0, 1e-12);        // (3 - 2) / 0.5
  EXPECT_NEAR(competition(-0.7, 2.0, 0.0), 0.7, 1e-12);       // gamma 0: |q|
}

TEST(GaborGrid, KernelIsOddUnitEnergyAndOriented) {
  const double w = 2 * std::numbers::pi / 8;
  const cv::Mat1f h = oddGaborKernel(11, 2.0, w, 0.0);  // horizontal edges: carrier along y
  const cv::Mat1f v = oddGaborKernel(11, 2.0, w, std::numbers::pi / 2);
  double energy = 0;
  for (int y = 0; y < 11; ++y)
    for (int x = 0; x < 11; ++x) {
      energy += h(y, x) * h(y, x);
      EXPECT_NEAR(h(y, x), -h(10 - y, 10 - x), 1e-6);
      EXPECT_NEAR(h(y, x), h(y, 10 - x), 1e-6);  // constant along the edge's direction (x)
      EXPECT_NEAR(std::abs(v(y, x)), std::abs(h(x, y)), 1e-6);  // v is h transposed
    }
  EXPECT_NEAR(energy, 1.0, 1e-5);
  // Hand value of the unnormalised kernel ratio: k(dy=2) / k(dy=1) at x = 0.
  const double expect = std::sin(2 * w) * std::exp(-4 / 8.0) / (std::sin(w) * std::exp(-1 / 8.0));
  EXPECT_NEAR(h(7, 5) / h(6, 5), expect, 1e-5);
}

TEST(GaborGrid, VerticalStripesExciteTheVerticalEdgeLayer) {
  const GaborGrid g = make();
  const GridLayout& l = g.layout();
  const DenseDescriptor v = g.computeDense(stripes({64, 48}, 8, true));
  const DenseDescriptor h = g.computeDense(stripes({64, 48}, 8, false));
  // Layer 0: edges at 0 deg (horizontal); layer 1: edges at 90 deg (vertical).
  EXPECT_GT(layerSum(v, l, 1), 10 * layerSum(v, l, 0) + 1.0);
  EXPECT_GT(layerSum(h, l, 0), 10 * layerSum(h, l, 1) + 1.0);
  // At the full resolution too (resized by 10).
  const DenseDescriptor big = g.computeDense(stripes({640, 480}, 80, true));
  EXPECT_GT(layerSum(big, l, 1), 10 * layerSum(big, l, 0) + 1.0);
}

TEST(GaborGrid, UniformImageIsBlankAndTexturedIsNot) {
  const GaborGrid g = make();
  for (int grey : {0, 128, 255}) {
    const DescriptorValue d = g.compute(cv::Mat(48, 64, CV_8UC3, cv::Scalar::all(grey)));
    for (double v : std::get<DenseDescriptor>(d).values) EXPECT_EQ(v, 0.0);
    EXPECT_TRUE(g.isBlank(d)) << grey;
  }
  EXPECT_FALSE(g.isBlank(g.compute(randomImage({64, 48}, 1, 3))));
  EXPECT_FALSE(g.isBlank(g.compute(stripes({64, 48}, 8, true))));
}

TEST(GaborGrid, InvariantToABrightnessGain) {
  const GaborGrid g = make();
  cv::Mat1b a = randomImage({64, 48}, 1, 4), half(a.size());
  for (size_t i = 0; i < a.total(); ++i) {
    a.data[i] = static_cast<uint8_t>(a.data[i] & ~1);  // even, so halving is exact
    half.data[i] = static_cast<uint8_t>(a.data[i] / 2);
  }
  const DenseDescriptor d1 = g.computeDense(a);
  const DenseDescriptor d2 = g.computeDense(half);
  for (size_t i = 0; i < d1.values.size(); ++i) EXPECT_NEAR(d1.values[i], d2.values[i], 1e-5);
}

// ---- A plain reference: direct loops, no OpenCV filtering. ----

// The stages of the plain reference: the z-scored input, the competed
// responses over the valid region (VW x VH, starting m pixels in), the units.
struct Reference {
  std::vector<double> z;
  int m = 0, VW = 0, VH = 0;
  std::vector<std::vector<double>> r;
  std::vector<double> units;
};

Reference reference(const cv::Mat1b& image, const GaborGridOptions& o) {
  const int W = image.cols, H = image.rows;
  std::vector<double> z(static_cast<size_t>(W * H));
  double mean = 0;
  for (int i = 0; i < W * H; ++i) mean += image.data[i] / 255.0;
  mean /= W * H;
  double var = 0;
  for (int i = 0; i < W * H; ++i) var += std::pow(image.data[i] / 255.0 - mean, 2);
  const double sd = std::max(std::sqrt(var / (W * H)), o.min_std);
  for (int i = 0; i < W * H; ++i) z[static_cast<size_t>(i)] = (image.data[i] / 255.0 - mean) / sd;

  const int n = o.orientations;
  const int largest_half = static_cast<int>(
      std::lround((o.filter_size - 1) / 2 * std::pow(o.scale_factor, o.scales - 1)));
  const int m = largest_half;
  const int VW = W - 2 * m, VH = H - 2 * m;
  // q[layer][y][x] over the valid region.
  std::vector<std::vector<double>> q(static_cast<size_t>(o.scales * n),
                                     std::vector<double>(static_cast<size_t>(VW * VH)));
  for (int sc = 0; sc < o.scales; ++sc) {
    const double f = std::pow(o.scale_factor, sc);
    const int half = static_cast<int>(std::lround((o.filter_size - 1) / 2 * f));
    const double sigma = o.sigma * f, omega = o.frequency / f;
    for (int l = 0; l < n; ++l) {
      const double th = l * std::numbers::pi / n;
      std::vector<double> k;
      double e = 0;
      for (int dy = -half; dy <= half; ++dy)
        for (int dx = -half; dx <= half; ++dx) {
          const double u = -dx * std::sin(th) + dy * std::cos(th);
          k.push_back(std::sin(omega * u) * std::exp(-(dx * dx + dy * dy) / (2 * sigma * sigma)));
          e += k.back() * k.back();
        }
      for (double& v : k) v /= std::sqrt(e);
      for (int y = 0; y < VH; ++y)
        for (int x = 0; x < VW; ++x) {
          double s = 0;
          size_t i = 0;
          for (int dy = -half; dy <= half; ++dy)
            for (int dx = -half; dx <= half; ++dx)
              s += k[i++] * z[static_cast<size_t>((y + m + dy) * W + x + m + dx)];
          q[static_cast<size_t>(sc * n + l)][static_cast<size_t>(y * VW + x)] = s;
        }
    }
  }
  // Competition across orientations within a scale.
  auto r = q;
  for (int sc = 0; sc < o.scales; ++sc)
    for (int p = 0; p < VW * VH; ++p) {
      double M = 0;
      for (int l = 0; l < n; ++l)
        M = std::max(M, std::abs(q[static_cast<size_t>(sc * n + l)][static_cast<size_t>(p)]));
      for (int l = 0; l < n; ++l) {
        const double a = std::abs(q[static_cast<size_t>(sc * n + l)][static_cast<size_t>(p)]);
        r[static_cast<size_t>(sc * n + l)][static_cast<size_t>(p)] =
            std::max(0.0, a - o.gamma * M) / (1 - o.gamma);
      }
    }
  // Grid and pooling.
  const int cols = VW / o.spacing, rows = VH / o.spacing;
  const double x0 = m + (VW - cols * o.spacing) / 2.0 + (o.spacing - 1) / 2.0;
  const double y0 = m + (VH - rows * o.spacing) / 2.0 + (o.spacing - 1) / 2.0;
  const double s = o.receptive_field;
  std::vector<double> out;
  for (size_t L = 0; L < r.size(); ++L)
    for (int i = 0; i < rows; ++i)
      for (int j = 0; j < cols; ++j) {
        const double cx = x0 + j * o.spacing, cy = y0 + i * o.spacing;
        double sum = 0;
        for (int y = 0; y < VH; ++y)
          for (int x = 0; x < VW; ++x) {
            const double dx = x + m - cx, dy = y + m - cy;
            if (std::abs(dx) > 3 * s || std::abs(dy) > 3 * s) continue;
            const double g =
                std::exp(-(dx * dx + dy * dy) / (2 * s * s)) / (2 * std::numbers::pi * s * s);
            const double v = r[L][static_cast<size_t>(y * VW + x)];
            sum += g * (v >= o.delta ? 1.0 : 0.0) * v;
          }
        out.push_back(std::tanh(sum));
      }
  return {z, m, VW, VH, r, out};
}

void expectAgreesWithReference(const Json& j, cv::Size size, unsigned seed) {
  const GaborGridOptions o = optionsFromJson<GaborGridOptions>(j, "gabor_grid");
  const GaborGrid g(o);
  const cv::Mat1b image = randomImage(size, 1, seed);
  const std::vector<double> want = reference(image, o).units;
  const DenseDescriptor got = g.computeDense(image);
  ASSERT_EQ(got.values.size(), want.size());
  double active = 0;
  for (size_t i = 0; i < want.size(); ++i) {
    EXPECT_NEAR(got.values[i], want[i], 2e-5) << "unit " << i;
    active += want[i] > 0.01;
  }
  EXPECT_GT(active, want.size() / 4.0);  // the comparison is not of zeros
}

TEST(GaborGrid, AgreesWithAPlainReference) {
  // Three orientations, odd spacing with leftover pixels, a small receptive field.
  expectAgreesWithReference({{"image_width", 30},
                             {"image_height", 23},
                             {"filter_size", 7},
                             {"sigma", 1.5},
                             {"orientations", 3},
                             {"spacing", 5},
                             {"receptive_field", 2.0},
                             {"delta", 0.3}},
                            {30, 23},
                            5);
  // The published settings on a 64x48 image.
  expectAgreesWithReference(Json::object(), {64, 48}, 6);
  // Two scales (kernels 7 and 13), four orientations.
  expectAgreesWithReference({{"image_width", 32},
                             {"image_height", 26},
                             {"filter_size", 7},
                             {"scales", 2},
                             {"orientations", 4},
                             {"spacing", 4},
                             {"receptive_field", 1.5},
                             {"delta", 0.2}},
                            {32, 26},
                            7);
}

void expectRejected(const Json& j, const std::string& key, const std::string& range) {
  try {
    make(j);
    FAIL() << j.dump();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kConfig);
    const std::string what = e.what();
    EXPECT_NE(what.find("'" + key + "'"), std::string::npos) << what;
    EXPECT_NE(what.find(range), std::string::npos) << what;
  }
}

TEST(GaborGrid, BadOptionsRejected) {
  expectRejected({{"filter_size", 10}}, "filter_size", "odd");
  expectRejected({{"filter_size", 1}}, "filter_size", "[3, 48]");
  expectRejected({{"sigma", 0.0}}, "sigma", "(0, 1e9]");
  expectRejected({{"sigma", -2.0}}, "sigma", "(0, 1e9]");
  expectRejected({{"gamma", 1.0}}, "gamma", "[0, 1)");
  expectRejected({{"gamma", -0.1}}, "gamma", "[0, 1)");
  expectRejected({{"spacing", 39}}, "spacing", "[1, 38]");  // valid region 54 x 38
  expectRejected({{"spacing", 0}}, "spacing", "[1, 38]");
  expectRejected({{"frequency", 0.0}}, "frequency", "(0, pi]");
  expectRejected({{"frequency", 4.0}}, "frequency", "(0, pi]");
  expectRejected({{"orientations", 0}}, "orientations", "[1, 32]");
  expectRejected({{"receptive_field", 0.0}}, "receptive_field", "(0, 1e9]");
  expectRejected({{"delta", -0.1}}, "delta", "[0.0");
  expectRejected({{"epsilon", 0.0}}, "epsilon", "(0, 1e9]");
  expectRejected({{"blank_threshold", 1.5}}, "blank_threshold", "[0.0, 1.0]");
  expectRejected({{"expectation_window", -1}}, "expectation_window", "[0,");
  expectRejected({{"image_width", 2}}, "image_width", "[3, 4096]");
  expectRejected({{"sigma", "2"}}, "sigma", "a number");
  expectRejected({{"sigmaa", 2.0}}, "sigmaa", "valid keys: image_width");
  // Three scales of 11 pixels by 2: a 41-pixel kernel leaves 64x48 a 24x8 region.
  expectRejected({{"scales", 3}, {"spacing", 9}}, "spacing", "[1, 8]");
  expectRejected({{"scales", 4}}, "filter_size", "does not fit");
}

TEST(GaborGrid, StagesShowInputLayersAndGrids) {
  // A 64x48 grey frame (no resampling) against the plain reference: the
  // input as z-scores over -3..3, each layer's r over 0..(largest r), each
  // grid of units over 0..1, enlarged 6, 6 and 32 times.
  const GaborGridOptions o = optionsFromJson<GaborGridOptions>(Json::object(), "gabor_grid");
  const GaborGrid g(o);
  const cv::Mat1b image = randomImage({64, 48}, 1, 8);
  const Reference ref = reference(image, o);
  const std::vector<Stage> s = g.stages(image);
  ASSERT_EQ(s.size(), 5u);  // input, then response and grid of each layer
  EXPECT_EQ(s[0].name, "input, z-score -3..3");
  EXPECT_EQ(s[1].name, "edges at 0 deg: r after competition");
  EXPECT_EQ(s[2].name, "edges at 0 deg: complex cells 0..1");
  EXPECT_EQ(s[3].name, "edges at 90 deg: r after competition");
  EXPECT_EQ(s[4].name, "edges at 90 deg: complex cells 0..1");
  for (const Stage& st : s) EXPECT_EQ(st.image.type(), CV_8UC1) << st.name;
  ASSERT_EQ(s[0].image.size(), cv::Size(64 * 6, 48 * 6));
  ASSERT_EQ(s[1].image.size(), cv::Size(54 * 6, 38 * 6));  // the valid region, 5 pixels in
  ASSERT_EQ(s[3].image.size(), cv::Size(54 * 6, 38 * 6));
  ASSERT_EQ(s[2].image.size(), cv::Size(9 * 32, 6 * 32));
  ASSERT_EQ(s[4].image.size(), cv::Size(9 * 32, 6 * 32));
  // Each shown pixel is a zoom x zoom block: check its first and last pixel.
  const auto block = [](const cv::Mat& m, int zoom, int y, int x, double want) {
    for (const auto& [dy, dx] : {std::pair{0, 0}, std::pair{zoom - 1, zoom - 1}}) {
      const int got = m.at<uint8_t>(y * zoom + dy, x * zoom + dx);
      if (std::abs(got - want) > 1.0)
        return ::testing::AssertionFailure()
               << "(" << y << ", " << x << "): " << got << " vs " << want;
    }
    return ::testing::AssertionSuccess();
  };
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x) {
      const double z = ref.z[static_cast<size_t>(y * 64 + x)];
      ASSERT_LT(std::abs(z), 3.0);  // no saturation: the byte shows z
      EXPECT_TRUE(block(s[0].image, 6, y, x, (z + 3) * 255 / 6));
    }
  double hi = 0;
  for (const auto& layer : ref.r) hi = std::max(hi, *std::max_element(layer.begin(), layer.end()));
  ASSERT_GT(hi, 1.0);
  for (int l = 0; l < 2; ++l) {
    for (int y = 0; y < ref.VH; ++y)
      for (int x = 0; x < ref.VW; ++x)
        EXPECT_TRUE(
            block(s[1 + 2 * l].image,
                  6,
                  y,
                  x,
                  ref.r[static_cast<size_t>(l)][static_cast<size_t>(y * ref.VW + x)] * 255 / hi));
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 9; ++j)
        EXPECT_TRUE(block(s[2 + 2 * l].image,
                          32,
                          i,
                          j,
                          ref.units[static_cast<size_t>((l * 6 + i) * 9 + j)] * 255));
  }
  // With scales, the labels name the scale: layer 5 of 2 scales x 4 orientations is scale 1 at 45
  // deg.
  const std::vector<Stage> t =
      make({{"filter_size", 7}, {"scales", 2}, {"orientations", 4}}).stages(image);
  ASSERT_EQ(t.size(), 17u);
  EXPECT_EQ(t[1 + 2 * 5].name, "scale 1, edges at 45 deg: r after competition");
}

TEST(GaborGrid, BlankMeansEveryUnitBelowTheThreshold) {
  // The quantity compared with blank_threshold (0.05) is the largest unit.
  const GaborGrid g = make();
  const auto frame = [](double largest) {
    DenseDescriptor d{12, 9, std::vector<double>(108, 0.01)};
    d.values[57] = largest;
    return DescriptorValue(d);
  };
  EXPECT_TRUE(g.isBlank(frame(0.04)));   // just below
  EXPECT_FALSE(g.isBlank(frame(0.06)));  // just above
  EXPECT_FALSE(g.isBlank(frame(0.05)));  // equal is not below
  EXPECT_TRUE(g.isBlank(frame(std::nextafter(0.05, 0.0))));
  const GaborGrid g2 = make({{"blank_threshold", 0.2}});
  EXPECT_TRUE(g2.isBlank(frame(0.15)));
  EXPECT_FALSE(g2.isBlank(frame(0.25)));
  EXPECT_FALSE(g.isBlank(DescriptorValue(FeatureSet{})));  // no dense units: never blank
}

TEST(GaborGrid, OneResponsePixelGivesHandComputedUnitsAndBlankness) {
  // Defaults: margin 5, cell (0, 0) centred at image (7.5, 8.5). A single r at
  // response pixel (x 2, y 3), image (7, 8), sits half a pixel from that
  // centre each way: weight exp(-(0.25 + 0.25) / (2 s^2)) / (2 pi s^2), s = 3,
  // = exp(-1/36) / (18 pi) = 0.0171995; the unit is tanh(weight r).
  const GaborGrid g = make();
  ASSERT_DOUBLE_EQ(g.layout().x0, 7.5);
  ASSERT_DOUBLE_EQ(g.layout().y0, 8.5);
  const auto units = [&](float r) {
    std::vector<cv::Mat1f> resp;
    for (int l = 0; l < 2; ++l) resp.push_back(cv::Mat1f(38, 54, 0.0f));
    resp[0](3, 2) = r;
    return g.pool(resp);
  };
  const double pi = std::numbers::pi;
  const double w00 = std::exp(-1.0 / 36) / (18 * pi);
  ASSERT_NEAR(w00, 0.0171995, 1e-7);
  const double w01 =
      std::exp(-(6.5 * 6.5 + 0.25) / 18) / (18 * pi);  // cell (0, 1) at x 13.5: 0.0016680
  const double w11 = std::exp(-(2 * 6.5 * 6.5) / 18) / (18 * pi);  // cell (1, 1): 0.000162
  const DenseDescriptor four = units(4.0f);
  EXPECT_NEAR(four.values[0], std::tanh(4 * w00), 1e-6);  // 0.068692
  EXPECT_NEAR(four.values[1], std::tanh(4 * w01), 1e-6);  // x 13.5: d = 6.5 < 3 s
  EXPECT_NEAR(four.values[9], std::tanh(4 * w01), 1e-6);  // cell (1, 0) at y 14.5
  EXPECT_NEAR(four.values[10], std::tanh(4 * w11), 1e-6);
  EXPECT_EQ(four.values[2], 0.0);  // x 19.5: d = 12.5 > 3 s, outside the receptive field
  for (size_t i = 54; i < 108; ++i) EXPECT_EQ(four.values[i], 0.0);  // the other layer
  EXPECT_FALSE(g.isBlank(DescriptorValue(four)));                    // 0.0687 >= 0.05
  const DenseDescriptor two = units(2.0f);
  EXPECT_NEAR(two.values[0], std::tanh(2 * w00), 1e-6);  // 0.034385
  EXPECT_TRUE(g.isBlank(DescriptorValue(two)));          // < 0.05
  // delta = 0.7: r below it is not pooled; at or above it is.
  EXPECT_EQ(units(0.69f).values[0], 0.0);
  EXPECT_NEAR(units(0.7f).values[0], std::tanh(0.7f * w00), 1e-7);
  EXPECT_NEAR(units(0.71f).values[0], std::tanh(0.71f * w00), 1e-7);
}

TEST(GaborGrid, ColourFrameIsItsChannelMean) {
  cv::Mat1b t(48, 64);
  std::mt19937 rng(9);
  for (auto& v : t) v = static_cast<uint8_t>(40 + rng() % 176);  // [40, 215]: offsets stay in range
  const cv::Mat3b c = testing::colourWithMean(t, 10);
  const GaborGrid g = make();
  const cv::Mat1f zc = g.normalisedInput(c), zt = g.normalisedInput(t);
  // z at (0, 0) by hand from the grey values.
  double mean = 0, var = 0;
  for (uint8_t v : t) mean += v / 255.0;
  mean /= 64 * 48;
  for (uint8_t v : t) var += (v / 255.0 - mean) * (v / 255.0 - mean);
  EXPECT_NEAR(zc(0, 0), (t(0, 0) / 255.0 - mean) / std::sqrt(var / (64 * 48)), 1e-5);
  double max_diff = 0;
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x)
      max_diff = std::max(max_diff, static_cast<double>(std::abs(zc(y, x) - zt(y, x))));
  EXPECT_LT(max_diff, 1e-5);
  const auto uc = g.computeDense(c).values, ut = g.computeDense(t).values;
  for (size_t i = 0; i < uc.size(); ++i) EXPECT_NEAR(uc[i], ut[i], 1e-5) << i;
  // Twice the size in 2x2 blocks: the area resize is exact, the grey the same.
  cv::Mat3b big;
  cv::resize(c, big, {128, 96}, 0, 0, cv::INTER_NEAREST);
  const cv::Mat1f zb = g.normalisedInput(big);
  max_diff = 0;
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x)
      max_diff = std::max(max_diff, static_cast<double>(std::abs(zb(y, x) - zt(y, x))));
  EXPECT_LT(max_diff, 1e-5);
}

TEST(GaborGrid, FaintFramesAreScaledByTheStdFloor) {
  // Two grey levels in alternate columns: the std (grey / 255) is half their
  // difference. Above min_std 0.01 the input is +-1; below it, +-std / 0.01.
  const auto input = [](int lo, int hi) {
    cv::Mat1b m(48, 64);
    for (int y = 0; y < 48; ++y)
      for (int x = 0; x < 64; ++x) m(y, x) = static_cast<uint8_t>(x % 2 ? hi : lo);
    return make().normalisedInput(m);
  };
  const cv::Mat1f above = input(120, 126);  // std 3 / 255 = 0.01176
  EXPECT_NEAR(above(0, 0), -1.0, 1e-5);
  EXPECT_NEAR(above(0, 1), 1.0, 1e-5);
  const cv::Mat1f below = input(122, 126);  // std 2 / 255 = 0.00784: (2 / 255) / 0.01 = 0.784314
  EXPECT_NEAR(below(0, 0), -0.784314, 1e-5);
  EXPECT_NEAR(below(5, 7), 0.784314, 1e-5);
  const cv::Mat1f faint = input(127, 128);  // std 0.5 / 255: 0.196078
  EXPECT_NEAR(faint(0, 1), 0.196078, 1e-5);
}

TEST(GaborGrid, CorridorFramesCarryInformation) {
  const std::filesystem::path root = testing::sharedData("corridor-160x120");
  RATVISION_REQUIRE_SHARED_DATA(root / "ref");
  RATVISION_REQUIRE_SHARED_DATA(root / "query");
  const GaborGrid g = make();
  size_t frames = 0, blank = 0, units = 0;
  double activity = 0;
  for (const char* traversal : {"ref", "query"}) {
    auto seq = datasets::openImageFolder(root / traversal);
    for (size_t i = 0; i < seq->size(); ++i) {
      const DescriptorValue v = g.compute(seq->frame(i));
      for (double x : std::get<DenseDescriptor>(v).values) activity += x, ++units;
      blank += g.isBlank(v);
      ++frames;
    }
  }
  ASSERT_EQ(frames, 222u);
  const double blank_fraction = static_cast<double>(blank) / frames;
  const double mean_activity = activity / units;
  RecordProperty("blank_fraction", std::to_string(blank_fraction));
  RecordProperty("mean_activity", std::to_string(mean_activity));
  std::printf("corridor: %zu frames, blank fraction %.4f, mean unit activity %.4f\n",
              frames,
              blank_fraction,
              mean_activity);
  EXPECT_LE(blank_fraction, 0.05);
  EXPECT_GE(mean_activity, 0.05);
  EXPECT_LE(mean_activity, 0.95);
}

}  // namespace
}  // namespace ratvision::descriptors
