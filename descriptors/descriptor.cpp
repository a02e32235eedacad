#include "descriptors/descriptor.h"

#include <cstdio>

#include "common/error.h"
#include "descriptors/factories.h"
#include "descriptors/intensity_profile.h"

namespace ratvision::descriptors {
namespace {

struct Entry {
  const char* name;
  std::unique_ptr<Descriptor> (*create)(const Json&, const std::string&);
};
constexpr Entry kDescriptors[] = {
    {"intensity_profile", createIntensityProfile},
    {"ft_profile", createFtProfile},
    {"gabor_grid", createGaborGrid},
    {"orb", createOrb},
};

}  // namespace

std::unique_ptr<Descriptor> createIntensityProfile(const Json& options, const std::string& where) {
  return std::make_unique<IntensityProfile>(optionsFromJson<IntensityProfileOptions>(options, where));
}

std::vector<std::string> Descriptor::names() {
  std::vector<std::string> out;
  for (const auto& e : kDescriptors) out.emplace_back(e.name);
  return out;
}

std::unique_ptr<Descriptor> Descriptor::create(const std::string& name, const Json& options,
                                               const std::string& where) {
  const std::string prefix = where.empty() ? "" : where + ": ";
  for (const auto& e : kDescriptors)
    if (name == e.name) return e.create(options, prefix + e.name);
  std::string list;
  for (const auto& n : names()) list += (list.empty() ? "" : ", ") + n;
  throwConfig(prefix + "unknown descriptor '" + abbreviate(name) + "'; valid descriptors: " + list);
}

void FeatureMatching::check(const std::string& where) const {
  const FeatureMatching& o = *this;
  if (!(o.ratio > 0.0 && o.ratio <= 1.0))
    throwConfig(where + ": key 'ratio' = " + Json(o.ratio).dump() + " is out of range (0, 1] (1 = no ratio test)");
  if (o.ratio >= 1.0 && !o.mutual)
    throwConfig(where + ": keys 'ratio' = 1 and 'mutual' = false leave no match test; set ratio in (0, 1) or mutual");
  if (o.index != "lsh" && o.index != "brute_force")
    throwConfig(where + ": key 'index' = '" + abbreviate(o.index) + "' is not one of: lsh, brute_force");
  checkRange(where, "max_hamming", o.max_hamming, 0, 256);
  checkRange(where, "lsh_tables", o.lsh_tables, 1, 64);
  checkRange(where, "lsh_key_bits", o.lsh_key_bits, 1, 32);
  checkRange(where, "lsh_multi_probe", o.lsh_multi_probe, 0, 3);
  checkRange(where, "lsh_neighbours", o.lsh_neighbours, 1, 256);
  checkRange(where, "lsh_seed", o.lsh_seed, 0, 2147483647);
  checkRange(where, "candidates", o.candidates, 1, 100000);
  checkRange(where, "ransac_threshold", o.ransac_threshold, 1e-3, 1e3);
}

Json valueToJson(const DescriptorValue& value) {
  if (const auto* d = std::get_if<DenseDescriptor>(&value)) {
    return {{"type", "dense"}, {"shape", {d->rows, d->cols}}, {"values", d->values}};
  }
  const auto& f = std::get<FeatureSet>(value);
  Json keypoints = Json::array(), descriptors = Json::array();
  for (size_t i = 0; i < f.keypoints.size(); ++i) {
    const cv::KeyPoint& k = f.keypoints[i];
    keypoints.push_back({{"x", k.pt.x}, {"y", k.pt.y}, {"size", k.size}, {"angle", k.angle},
                         {"response", k.response}, {"octave", k.octave}});
    std::string hex;
    char buf[3];
    for (int c = 0; c < f.descriptors.cols; ++c) {
      std::snprintf(buf, sizeof buf, "%02x", f.descriptors.at<uint8_t>(static_cast<int>(i), c));
      hex += buf;
    }
    descriptors.push_back(hex);
  }
  return {{"type", "features"}, {"count", f.keypoints.size()}, {"keypoints", keypoints},
          {"descriptors", descriptors}};
}

}  // namespace ratvision::descriptors
