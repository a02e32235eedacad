// The ORB descriptor: options, empty templates, colour vs grey, upscale,
// and recognition of a rotated, shifted copy among other places.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "datasets/synthetic_world.h"
#include "descriptors/descriptor.h"
#include "descriptors/orb.h"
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

TEST(Orb, PresetsCreate) {
  size_t n = 0;
  for (const auto& p : builtinPresets()) {
    if (p.descriptor != "orb") continue;
    ++n;
    EXPECT_NO_THROW(Descriptor::create(p.descriptor, p.options)) << p.name;
  }
  EXPECT_GE(n, 1u);
  const Json o = Descriptor::create("orb", findPreset("orb_murartal").options)->options();
  EXPECT_EQ(o["scale_factor"], 1.2);
  EXPECT_EQ(o["nlevels"], 8);
  EXPECT_EQ(o["fast_threshold"], 20);
}

}  // namespace
}  // namespace ratvision::descriptors
