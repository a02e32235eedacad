#include "descriptors/orb.h"

#include <algorithm>
#include <cmath>

#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "descriptors/factories.h"

namespace ratvision::descriptors {
namespace {

cv::Mat toGrey(const cv::Mat& image) {
  if (image.empty()) throwInput("orb: empty image");
  if (image.depth() != CV_8U) throwInput("orb: expected an 8-bit image, got depth " + std::to_string(image.depth()));
  cv::Mat grey;
  switch (image.channels()) {
    case 1: grey = image; break;
    case 3: cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY); break;
    case 4: cv::cvtColor(image, grey, cv::COLOR_BGRA2GRAY); break;
    default: throwInput("orb: expected 1, 3 or 4 channels, got " + std::to_string(image.channels()));
  }
  return grey;
}

}  // namespace

void OrbOptions::check(const std::string& where) const {
  checkRange(where, "nfeatures", nfeatures, 1, 100000);
  if (!(scale_factor > 1.0 && scale_factor <= 4.0))
    throwConfig(where + ": key 'scale_factor' = " + Json(scale_factor).dump() + " is out of range (1, 4]");
  checkRange(where, "nlevels", nlevels, 1, 32);
  checkRange(where, "fast_threshold", fast_threshold, 1, 254);
  checkRange(where, "edge_threshold", edge_threshold, 0, 255);
  checkRange(where, "patch_size", patch_size, 2, 255);
  checkRange(where, "upscale", upscale, 1.0, 16.0);
  checkRange(where, "match_threshold", match_threshold, 0.0, 1.0);
  comparison().check(where);  // the matching keys, named as in the ORB options
}

FeatureMatching OrbOptions::comparison() const {
  FeatureMatching m;
  m.ratio = ratio;
  m.mutual = mutual;
  m.max_hamming = max_hamming;
  m.index = index;
  m.lsh_tables = lsh_tables;
  m.lsh_key_bits = lsh_key_bits;
  m.lsh_multi_probe = lsh_multi_probe;
  m.lsh_neighbours = lsh_neighbours;
  m.lsh_seed = lsh_seed;
  m.candidates = candidates;
  m.geometric_check = geometric_check;
  m.ransac_threshold = ransac_threshold;
  return m;
}

Orb::Orb(const OrbOptions& options) : options_(options) { options_.check("orb"); }

void Orb::checkImageSize(cv::Size size) const {
  if (size.width <= 0 || size.height <= 0) throwInput("orb: empty image size");
  // ORB finds nothing within its border of the edge: such frames would all
  // be empty templates, which is no benchmark of ORB.
  const int border = std::max(options_.edge_threshold, options_.patch_size / 2 + 1);
  const int w = static_cast<int>(size.width * options_.upscale), h = static_cast<int>(size.height * options_.upscale);
  if (w <= 2 * border || h <= 2 * border) {
    const double need = (2.0 * border + 1) / std::min(size.width, size.height);
    throwConfig("orb: " + std::to_string(size.width) + "x" + std::to_string(size.height) +
                " images are too small for features with edge_threshold " +
                std::to_string(options_.edge_threshold) + " and patch_size " +
                std::to_string(options_.patch_size) + " (key 'upscale' = " + Json(options_.upscale).dump() +
                "; it needs to be at least " + Json(std::ceil(need * 10) / 10).dump() + ")");
  }
}

FeatureSet Orb::computeFeatures(const cv::Mat& image) const {
  cv::Mat grey = toGrey(image);
  const double s = options_.upscale;
  if (s != 1.0) cv::resize(grey, grey, cv::Size(), s, s, cv::INTER_LINEAR);
  FeatureSet out;
  out.descriptors = cv::Mat(0, 32, CV_8UC1);
  // Too small for a single patch: a valid, empty template.
  const int border = std::max(options_.edge_threshold, options_.patch_size / 2 + 1);
  if (grey.cols <= 2 * border || grey.rows <= 2 * border) return out;
  cv::Ptr<cv::ORB> orb = cv::ORB::create(options_.nfeatures, static_cast<float>(options_.scale_factor),
                                         options_.nlevels, options_.edge_threshold, 0, 2, cv::ORB::HARRIS_SCORE,
                                         options_.patch_size, options_.fast_threshold);
  cv::Mat desc;
  orb->detectAndCompute(grey, cv::noArray(), out.keypoints, desc);
  if (desc.empty() || out.keypoints.empty()) {
    out.keypoints.clear();
    return out;
  }
  out.descriptors = desc.isContinuous() ? desc : desc.clone();
  if (s != 1.0) {
    for (cv::KeyPoint& k : out.keypoints) {
      k.pt.x = static_cast<float>((k.pt.x + 0.5) / s - 0.5);
      k.pt.y = static_cast<float>((k.pt.y + 0.5) / s - 0.5);
      k.size = static_cast<float>(k.size / s);
    }
  }
  return out;
}

std::vector<Stage> Orb::stages(const cv::Mat& image) const {
  const FeatureSet f = computeFeatures(image);
  cv::Mat shown;
  cv::drawKeypoints(image.channels() == 4 ? toGrey(image) : image, f.keypoints, shown, cv::Scalar(0, 255, 0),
                    cv::DrawMatchesFlags::DRAW_RICH_KEYPOINTS);
  return {{"grey input", toGrey(image).clone()},
          {"ORB keypoints (" + std::to_string(f.keypoints.size()) + ")", shown}};
}

std::unique_ptr<Descriptor> createOrb(const Json& options, const std::string& where) {
  return std::make_unique<Orb>(optionsFromJson<OrbOptions>(options, where));
}

}  // namespace ratvision::descriptors
