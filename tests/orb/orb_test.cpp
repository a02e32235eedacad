// The ORB descriptor: options, empty templates, colour vs grey, upscale,
// and recognition of a rotated, shifted copy among other places.
#include "descriptors/orb.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "datasets/synthetic_world.h"
#include "descriptors/descriptor.h"
#include "descriptors/presets.h"
#include "matching/feature_store.h"
#include "matching/store.h"

namespace ratvision::descriptors {
namespace {

std::unique_ptr<Descriptor> orb(const Json& options = Json::object()) { return Descriptor::create("orb", options); }

const FeatureSet& features(const DescriptorValue& v) { return std::get<FeatureSet>(v); }

cv::Mat textured(uint32_t seed, cv::Size size = {320, 240}, double blur = 2.0) {
  cv::Mat img(size, CV_8UC1);
  cv::RNG rng(seed);
  rng.fill(img, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(img, img, cv::Size(0, 0), blur);
  cv::normalize(img, img, 0, 255, cv::NORM_MINMAX);
  return img;
}

TEST(Orb, DefaultsAndResolvedOptions) {
  auto d = orb();
  EXPECT_EQ(d->name(), "orb");
  const Json o = d->options();
  EXPECT_EQ(o["nfeatures"], 500);
  EXPECT_EQ(o["scale_factor"], 1.2);
  EXPECT_EQ(o["nlevels"], 8);
  EXPECT_DOUBLE_EQ(d->matchThreshold(), o["match_threshold"].get<double>());
  const auto m = std::get<FeatureMatching>(d->comparison());
  EXPECT_EQ(m.index, "lsh");
  EXPECT_EQ(m.lsh_tables, o["lsh_tables"].get<int>());
  EXPECT_EQ(m.lsh_neighbours, o["lsh_neighbours"].get<int>());
  EXPECT_EQ(o["lsh_seed"], 0);
  // Every matching key reaches the store's options.
  const auto seeded = std::get<FeatureMatching>(orb({{"lsh_seed", 7}})->comparison());
  EXPECT_EQ(seeded.lsh_seed, 7);
}

TEST(Orb, BadOptionsNameTheKeyAndRange) {
  auto message = [](const Json& o) -> std::string {
    try {
      Descriptor::create("orb", o);
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::kConfig);
      return e.what();
    }
    return "no error";
  };
  EXPECT_NE(message({{"nfeatures", 0}}).find("'nfeatures' = 0 is out of range [1, 100000]"), std::string::npos);
  EXPECT_NE(message({{"scale_factor", 1.0}}).find("'scale_factor' = 1.0 is out of range (1, 4]"), std::string::npos);
  EXPECT_NE(message({{"nlevels", 0}}).find("'nlevels'"), std::string::npos);
  EXPECT_NE(message({{"patch_size", 400}}).find("'patch_size' = 400 is out of range [2, 255]"), std::string::npos);
  EXPECT_NE(message({{"upscale", 0.5}}).find("'upscale'"), std::string::npos);
  EXPECT_NE(message({{"fast_threshold", 0}}).find("'fast_threshold'"), std::string::npos);
  EXPECT_NE(message({{"ratio", 1.0}, {"mutual", false}}).find("'mutual'"), std::string::npos);
  EXPECT_NE(message({{"ratio", 1.5}}).find("'ratio'"), std::string::npos);
  EXPECT_NE(message({{"index", "kd"}}).find("lsh, brute_force"), std::string::npos);
  EXPECT_NE(message({{"match_threshold", 2.0}}).find("'match_threshold'"), std::string::npos);
  EXPECT_NE(message({{"features", 100}}).find("unknown key 'features'"), std::string::npos);
  EXPECT_NE(message({{"nfeatures", "many"}}).find("must be an integer"), std::string::npos);
}

TEST(Orb, UniformAndTinyImagesGiveEmptyTemplates) {
  auto d = orb();
  for (const cv::Mat& img : {cv::Mat(240, 320, CV_8UC1, cv::Scalar(128)), cv::Mat(240, 320, CV_8UC3, cv::Scalar(9, 80, 200)),
                             textured(1, {40, 30}), textured(2, {1, 1})}) {
    const FeatureSet f = features(d->compute(img));
    EXPECT_TRUE(f.keypoints.empty());
    EXPECT_EQ(f.descriptors.rows, 0);
    EXPECT_EQ(f.descriptors.cols, 32);
    EXPECT_EQ(f.descriptors.type(), CV_8UC1);
    EXPECT_NO_THROW(d->stages(img));
  }
  // An empty template in a store is the worst distance, not a crash.
  auto store = matching::createStore(*d, matching::StorePath::kFast);
  store->add(d->compute(cv::Mat(120, 160, CV_8UC1, cv::Scalar(0))));
  const auto top = store->best(d->compute(textured(3)), 1, 1);
  ASSERT_EQ(top.size(), 1u);
  EXPECT_DOUBLE_EQ(top[0].error, 1.0);
}

TEST(Orb, FeaturesOfATexturedImage) {
  auto d = orb({{"nfeatures", 300}});
  const cv::Mat img = textured(4);
  const FeatureSet f = features(d->compute(img));
  EXPECT_GT(f.keypoints.size(), 200u);
  EXPECT_LE(f.keypoints.size(), 300u + 10u);  // OpenCV may keep a few ties over the count
  EXPECT_EQ(f.descriptors.rows, static_cast<int>(f.keypoints.size()));
  for (const auto& k : f.keypoints) {
    EXPECT_GE(k.pt.x, 0.f);
    EXPECT_LT(k.pt.x, 320.f);
  }
  // Grey and BGR input of the same grey values give the same features.
  cv::Mat bgr;
  cv::cvtColor(img, bgr, cv::COLOR_GRAY2BGR);
  const FeatureSet fc = features(d->compute(bgr));
  ASSERT_EQ(fc.keypoints.size(), f.keypoints.size());
  EXPECT_EQ(cv::norm(fc.descriptors, f.descriptors, cv::NORM_HAMMING), 0.0);
  const auto stages = d->stages(bgr);
  ASSERT_EQ(stages.size(), 2u);
  EXPECT_EQ(stages[1].image.size(), img.size());
  EXPECT_EQ(stages[1].image.type(), CV_8UC3);
}

TEST(Orb, UpscaleFindsFeaturesOnTinyImagesInInputCoordinates) {
  const cv::Mat tiny = textured(5, {64, 32}, 0.8);
  EXPECT_TRUE(features(orb()->compute(tiny)).keypoints.empty());  // 64x32 < 2 x edge 31 rows
  const FeatureSet up = features(orb({{"upscale", 4.0}})->compute(tiny));
  EXPECT_GT(up.keypoints.size(), 20u);
  for (const auto& k : up.keypoints) {
    EXPECT_GE(k.pt.x, -0.5f);
    EXPECT_LT(k.pt.x, 64.f);
    EXPECT_GE(k.pt.y, -0.5f);
    EXPECT_LT(k.pt.y, 32.f);
  }
}

TEST(Orb, RotatedShiftedCopyMatchesItsOriginal) {
  datasets::SynthOptions so;
  so.width = 320;
  so.height = 240;
  datasets::SyntheticWorld world(so);
  std::vector<cv::Mat> places;
  for (size_t f = 0; f < 440; f += 40) places.push_back(world.render(f));
  const size_t target = 5;
  cv::Mat copy;
  const cv::Mat rot = cv::getRotationMatrix2D({160.f, 120.f}, 12.0, 1.0) + (cv::Mat_<double>(2, 3) << 0, 0, 9, 0, 0, -6);
  cv::warpAffine(places[target], copy, rot, places[target].size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  for (const bool geometric : {false, true}) {
    for (const std::string index : {"lsh", "brute_force"}) {
      auto d = orb({{"index", index}, {"geometric_check", geometric}});
      auto store = matching::createStore(*d, matching::StorePath::kFast);
      for (const auto& p : places) store->add(d->compute(p));
      std::vector<matching::Match> all;
      const auto top = store->best(d->compute(copy), static_cast<uint32_t>(places.size()), 2, &all);
      ASSERT_EQ(top.size(), 2u);
      EXPECT_EQ(top[0].id, target) << index << " geometric " << geometric;
      EXPECT_LE(top[0].error, d->matchThreshold()) << index;
      EXPECT_GT(top[1].error, top[0].error + 0.05) << index;
    }
  }
}

// cv::ORB as the options describe it, run directly: the parameters the
// descriptor must pass through.
std::vector<cv::KeyPoint> directOrb(const cv::Mat& grey,
                                    const OrbOptions& o,
                                    cv::Mat* desc = nullptr) {
  cv::Ptr<cv::ORB> orb = cv::ORB::create(o.nfeatures,
                                         static_cast<float>(o.scale_factor),
                                         o.nlevels,
                                         o.edge_threshold,
                                         0,
                                         2,
                                         cv::ORB::HARRIS_SCORE,
                                         o.patch_size,
                                         o.fast_threshold);
  std::vector<cv::KeyPoint> k;
  cv::Mat d;
  orb->detectAndCompute(grey, cv::noArray(), k, d);
  if (desc) *desc = d;
  return k;
}

TEST(Orb, UpscaledKeypointsAreMappedBackByPixelCentres) {
  // Detection on the image enlarged s times; pixel centres map back as
  // x = (x_up + 0.5) / s - 0.5 (pixel i covers [i - 0.5, i + 0.5] at every
  // scale), sizes as size_up / s. Every other value is cv::ORB's, with the
  // options' parameters.
  OrbOptions o;
  o.nfeatures = 150;
  o.scale_factor = 1.3;
  o.nlevels = 3;
  o.fast_threshold = 12;
  o.edge_threshold = 15;
  o.patch_size = 19;
  o.upscale = 4.0;
  const cv::Mat tiny = textured(6, {64, 32}, 0.8);
  cv::Mat up;
  cv::resize(tiny, up, cv::Size(), 4.0, 4.0, cv::INTER_LINEAR);
  cv::Mat want_desc;
  const std::vector<cv::KeyPoint> want = directOrb(up, o, &want_desc);
  ASSERT_GT(want.size(), 30u);
  const FeatureSet got = Orb(o).computeFeatures(tiny);
  ASSERT_EQ(got.keypoints.size(), want.size());
  for (size_t i = 0; i < want.size(); ++i) {
    const cv::KeyPoint& g = got.keypoints[i];
    const cv::KeyPoint& w = want[i];
    EXPECT_NEAR(g.pt.x, (w.pt.x + 0.5) / 4 - 0.5, 1e-4) << i;
    EXPECT_NEAR(g.pt.y, (w.pt.y + 0.5) / 4 - 0.5, 1e-4) << i;
    EXPECT_NEAR(g.size, w.size / 4, 1e-4) << i;
    EXPECT_EQ(g.angle, w.angle) << i;
    EXPECT_EQ(g.response, w.response) << i;
    EXPECT_EQ(g.octave, w.octave) << i;
  }
  EXPECT_EQ(cv::norm(got.descriptors, want_desc, cv::NORM_HAMMING), 0.0);
}

TEST(Orb, CornersOfARectangleAreFoundWhereTheyAreInTheInput) {
  // A bright rectangle over pixels x 20..43, y 12..25 of a 64x40 image: in
  // pixel-centre coordinates its corners are (19.5 or 43.5, 11.5 or 25.5)
  // and its centre (31.5, 18.5). At every upscale ORB finds the four corners
  // within a pixel of the corner pixels, placed symmetrically, so their
  // centroid is the centre; dropping the half-pixel terms would move it by
  // 0.5 (1 - 1/s): 0.25, 0.333, 0.375 pixels for s = 2, 3, 4.
  cv::Mat1b m(40, 64, uint8_t{30});
  m(cv::Rect(20, 12, 24, 14)).setTo(220);
  for (double s : {2.0, 3.0, 4.0}) {
    const auto d =
        orb({{"upscale", s}, {"nlevels", 1}, {"edge_threshold", 15}, {"patch_size", 15}});
    const FeatureSet f = features(d->compute(m));
    ASSERT_EQ(f.keypoints.size(), 4u) << s;
    double cx = 0, cy = 0;
    for (const cv::KeyPoint& k : f.keypoints) {
      const double nx = k.pt.x < 31.5 ? 20 : 43, ny = k.pt.y < 18.5 ? 12 : 25;
      EXPECT_LT(std::abs(k.pt.x - nx), 0.5) << s << ": " << k.pt;
      EXPECT_LT(std::abs(k.pt.y - ny), 0.5) << s << ": " << k.pt;
      cx += k.pt.x / 4;
      cy += k.pt.y / 4;
    }
    EXPECT_NEAR(cx, 31.5, 0.02) << s;
    EXPECT_NEAR(cy, 18.5, 0.02) << s;
  }
}

TEST(Orb, ColourIsConvertedWithTheStandardWeights) {
  // grey = 0.114 B + 0.587 G + 0.299 R (OpenCV's BGR2GRAY). Each pixel's
  // channels differ from a grey value t by one of four offset triples whose
  // weighted sum is within 0.2 of zero, e.g. 0.114 (-40) + 0.587 (30) +
  // 0.299 (-44) = -0.106, so the pixel's grey value is t again; green alone,
  // the channel mean or swapped R and B weights give other images.
  static const int kOffsets[4][3] = {{-40, 30, -44}, {40, -30, 44}, {50, -10, 0}, {-50, 10, 0}};
  cv::Mat t = textured(7);
  t.convertTo(t, CV_8U, 155.0 / 255.0, 50);  // [50, 205]: every offset stays in range
  cv::Mat3b c(t.size());
  cv::RNG rng(8);
  int max_err = 0, green_off = 0;
  for (int y = 0; y < t.rows; ++y)
    for (int x = 0; x < t.cols; ++x) {
      const int* d = kOffsets[rng.uniform(0, 4)];
      const int v = t.at<uint8_t>(y, x);
      c(y, x) = cv::Vec3b(static_cast<uint8_t>(v + d[0]),
                          static_cast<uint8_t>(v + d[1]),
                          static_cast<uint8_t>(v + d[2]));
      const long hand = std::lround(0.114 * c(y, x)[0] + 0.587 * c(y, x)[1] + 0.299 * c(y, x)[2]);
      max_err = std::max(max_err, static_cast<int>(std::abs(hand - v)));
      green_off += c(y, x)[1] != v;
    }
  ASSERT_EQ(max_err, 0);        // the construction: the hand grey value is t
  ASSERT_GT(green_off, 70000);  // and green is not
  const auto d = orb();
  const cv::Mat shown = d->stages(c)[0].image;
  ASSERT_EQ(shown.type(), CV_8UC1);
  EXPECT_EQ(cv::norm(shown, t, cv::NORM_INF), 0.0);  // the grey input is t, pixel for pixel
  const FeatureSet fc = features(d->compute(c)), ft = features(d->compute(t));
  ASSERT_GT(ft.keypoints.size(), 100u);
  ASSERT_EQ(fc.keypoints.size(), ft.keypoints.size());
  for (size_t i = 0; i < ft.keypoints.size(); ++i)
    EXPECT_EQ(fc.keypoints[i].pt, ft.keypoints[i].pt) << i;
  EXPECT_EQ(cv::norm(fc.descriptors, ft.descriptors, cv::NORM_HAMMING), 0.0);
}

TEST(Orb, MurArtalPresetResolvesToItsSourceAndReachesOrb) {
  // config/orb_murartal.json (ORB-SLAM's settings) and the ORB defaults for
  // the rest, written out.
  const Preset& p = findPreset("orb_murartal");
  EXPECT_EQ(p.descriptor, "orb");
  const auto d = Descriptor::create(p.descriptor, p.options);
  const Json want =
      Json::parse(R"({"nfeatures": 1000, "scale_factor": 1.2, "nlevels": 8, "fast_threshold": 20,
    "edge_threshold": 19, "patch_size": 31, "upscale": 1.0, "ratio": 0.8, "mutual": true, "max_hamming": 64,
    "match_threshold": 0.92, "index": "lsh", "lsh_tables": 4, "lsh_key_bits": 12, "lsh_multi_probe": 0,
    "lsh_neighbours": 4, "lsh_seed": 0, "candidates": 10, "geometric_check": false, "ransac_threshold": 3.0})");
  EXPECT_EQ(d->options(), want);
  // The features are cv::ORB's with exactly these parameters: more than the
  // default 500 on a rich image, found 19 pixels from the edge.
  const cv::Mat img = textured(9, {320, 240}, 1.0);
  const OrbOptions o = optionsFromJson<OrbOptions>(p.options, "orb");
  const std::vector<cv::KeyPoint> direct = directOrb(img, o);
  const FeatureSet f = features(d->compute(img));
  ASSERT_EQ(f.keypoints.size(), direct.size());
  EXPECT_GT(f.keypoints.size(), 600u);
  for (size_t i = 0; i < direct.size(); ++i) {
    EXPECT_EQ(f.keypoints[i].pt, direct[i].pt) << i;
    EXPECT_EQ(f.keypoints[i].octave, direct[i].octave) << i;
  }
  const auto m = std::get<FeatureMatching>(d->comparison());
  EXPECT_DOUBLE_EQ(m.ratio, 0.8);
  EXPECT_TRUE(m.mutual);
  EXPECT_EQ(m.max_hamming, 64);
  EXPECT_EQ(m.lsh_key_bits, 12);
  EXPECT_EQ(m.candidates, 10);
  EXPECT_DOUBLE_EQ(m.ransac_threshold, 3.0);
}

TEST(Orb, ImagesMustExceedTwiceTheBorderAfterUpscaling) {
  // border = max(edge_threshold, patch_size / 2 + 1); the upscaled width and
  // height must exceed 2 border.
  const auto fits = [](const Json& o, cv::Size size) {
    try {
      orb(o)->checkImageSize(size);
      return true;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::kConfig);
      EXPECT_NE(std::string(e.what()).find("images are too small for features"), std::string::npos)
          << e.what();
      return false;
    }
  };
  const Json defaults = Json::object();
  EXPECT_FALSE(fits(defaults, {62, 100}));  // defaults: border 31
  EXPECT_TRUE(fits(defaults, {63, 100}));
  EXPECT_FALSE(fits(defaults, {100, 62}));
  EXPECT_TRUE(fits(defaults, {100, 63}));
  EXPECT_FALSE(fits({{"upscale", 2.0}}, {31, 100}));  // 62 upscaled
  EXPECT_TRUE(fits({{"upscale", 2.0}}, {32, 100}));
  EXPECT_FALSE(fits({{"edge_threshold", 5}}, {32, 50}));  // border 31 / 2 + 1 = 16
  EXPECT_TRUE(fits({{"edge_threshold", 5}}, {33, 50}));
  EXPECT_FALSE(fits({{"edge_threshold", 20}}, {40, 50}));  // border 20
  EXPECT_TRUE(fits({{"edge_threshold", 20}}, {41, 50}));
}

TEST(Orb, OptionLimitsOnBothSides) {
  const auto ok = [](const Json& o) {
    try {
      orb(o);
      return true;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("is out of range"), std::string::npos) << e.what();
      return false;
    }
  };
  EXPECT_TRUE(ok({{"scale_factor", 4.0}}));
  EXPECT_FALSE(ok({{"scale_factor", 4.0625}}));
  EXPECT_TRUE(ok({{"scale_factor", 1.0625}}));
  EXPECT_FALSE(ok({{"scale_factor", 1.0}}));
  EXPECT_TRUE(ok({{"upscale", 16.0}}));
  EXPECT_FALSE(ok({{"upscale", 16.5}}));
  EXPECT_TRUE(ok({{"upscale", 1.0}}));
  EXPECT_FALSE(ok({{"upscale", 0.5}}));
  EXPECT_TRUE(ok({{"nlevels", 32}}));
  EXPECT_FALSE(ok({{"nlevels", 33}}));
  EXPECT_TRUE(ok({{"fast_threshold", 254}}));
  EXPECT_FALSE(ok({{"fast_threshold", 255}}));
  EXPECT_TRUE(ok({{"edge_threshold", 255}}));
  EXPECT_FALSE(ok({{"edge_threshold", 256}}));
  EXPECT_TRUE(ok({{"patch_size", 2}}));
  EXPECT_FALSE(ok({{"patch_size", 1}}));
  EXPECT_TRUE(ok({{"match_threshold", 1.0}}));
  EXPECT_FALSE(ok({{"match_threshold", 1.0625}}));
  EXPECT_TRUE(ok({{"lsh_seed", 0}}));
  EXPECT_FALSE(ok({{"lsh_seed", -1}}));
  EXPECT_TRUE(ok({{"lsh_seed", 2147483647}}));
}

}  // namespace
}  // namespace ratvision::descriptors
