// Descriptor::matchingKeys(): runs that differ only in these keys share
// their descriptor values (eval/benchmark.cpp), so changing any of them must
// leave compute() exactly as it was; and each key must be a real option.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <variant>
#include <vector>

#include "common/error.h"
#include "datasets/synthetic_world.h"
#include "descriptors/descriptor.h"

namespace ratvision::descriptors {
namespace {

const std::vector<cv::Mat>& frames() {
  static const std::vector<cv::Mat> kFrames = [] {
    datasets::SynthOptions o;
    o.width = 160;
    o.height = 120;
    const datasets::SyntheticWorld world(o);
    std::vector<cv::Mat> f;
    for (size_t i : {0, 37, 150}) f.push_back(world.render(i));
    return f;
  }();
  return kFrames;
}

bool sameValue(const DescriptorValue& a, const DescriptorValue& b) {
  if (a.index() != b.index()) return false;
  if (const auto* da = std::get_if<DenseDescriptor>(&a)) {
    const auto& db = std::get<DenseDescriptor>(b);
    return da->rows == db.rows && da->cols == db.cols && da->values == db.values;
  }
  const auto& fa = std::get<FeatureSet>(a);
  const auto& fb = std::get<FeatureSet>(b);
  if (fa.keypoints.size() != fb.keypoints.size()) return false;
  for (size_t i = 0; i < fa.keypoints.size(); ++i) {
    const cv::KeyPoint &p = fa.keypoints[i], &q = fb.keypoints[i];
    if (p.pt != q.pt || p.size != q.size || p.angle != q.angle || p.octave != q.octave) return false;
  }
  return fa.descriptors.size() == fb.descriptors.size() &&
         (fa.descriptors.empty() || cv::norm(fa.descriptors, fb.descriptors, cv::NORM_HAMMING) == 0);
}

// Other valid values of an option to try, in order.
std::vector<Json> otherValues(const Json& v) {
  if (v.is_boolean()) return {!v.get<bool>()};
  if (v.is_number_integer()) return {v.get<int64_t>() / 2, v.get<int64_t>() + 1, v.get<int64_t>() - 1, v.get<int64_t>() + 2};
  if (v.is_number()) return {v.get<double>() * 0.5, v.get<double>() * 1.5 + 0.01};
  if (v.is_string()) return {"full", "central", "brute_force", "lsh"};
  return {};
}

TEST(Descriptors, MatchingKeysLeaveTheValuesAlone) {
  for (const std::string& name : Descriptor::names()) {
    const auto base = Descriptor::create(name, Json::object());
    const Json defaults = base->options();
    std::vector<DescriptorValue> want;
    for (const cv::Mat& f : frames()) want.push_back(base->compute(f));
    const std::vector<std::string> keys = base->matchingKeys();
    EXPECT_NE(std::find(keys.begin(), keys.end(), base->thresholdKey()), keys.end()) << name;
    for (const std::string& key : keys) {
      ASSERT_TRUE(defaults.contains(key)) << name << ": " << key << " is no option";
      bool tried = false;
      for (const Json& other : otherValues(defaults[key])) {
        if (other == defaults[key]) continue;
        Json options = defaults;
        options[key] = other;
        std::unique_ptr<Descriptor> changed;
        try {
          changed = Descriptor::create(name, options);
          changed->checkImageSize(frames()[0].size());
        } catch (const Error&) {
          continue;  // not a valid value here; try the next
        }
        tried = true;
        for (size_t i = 0; i < frames().size(); ++i) {
          EXPECT_TRUE(sameValue(changed->compute(frames()[i]), want[i])) << name << ": " << key << " = " << other;
        }
        if (key == base->thresholdKey()) {
          EXPECT_NE(changed->matchThreshold(), base->matchThreshold()) << name;
        }
        break;
      }
      EXPECT_TRUE(tried) << name << ": no other valid value of " << key << " to try";
    }
  }
}

}  // namespace
}  // namespace ratvision::descriptors
