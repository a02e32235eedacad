#pragma once

#include <string>

#include "descriptors/descriptor.h"

namespace ratvision::descriptors {

/// ORB features (Rublee et al. 2011, OpenCV's cv::ORB) as an appearance
/// template, compared by counting Hamming matches (matching/feature_matching.h):
/// distance d = 1 - m / sqrt(n_q * n_t), 1 when either set is empty.
/// Defaults: OpenCV's ORB defaults (500 features, scale 1.2, 8 levels,
/// FAST 20, edge 31, patch 31) and the store's LSH parameters measured in
/// docs/descriptors-orb.md.
struct OrbOptions {
  int nfeatures = 500;          // features kept per frame, count
  double scale_factor = 1.2;    // pyramid scale between levels, ratio > 1
  int nlevels = 8;              // pyramid levels, count
  int fast_threshold = 20;      // FAST corner threshold, grey levels
  int edge_threshold = 31;      // border without features, pixels (of the upscaled image)
  int patch_size = 31;          // oriented BRIEF patch side, pixels (of the upscaled image)
  double upscale = 1.0;         // resize the image up by this factor before detection (tiny images)
  double ratio = 0.8;           // Lowe ratio test: d1 < ratio * d2; 1 = off
  bool mutual = true;           // require mutual nearest neighbours (cross-check)
  int max_hamming = 64;         // a nearest neighbour further than this is no match, bits
  double match_threshold = 0.92;  // a template matches when its distance is <= this, [0, 1]
  std::string index = "lsh";    // store search: "lsh" or "brute_force"
  int lsh_tables = 4;           // LSH hash tables
  int lsh_key_bits = 12;        // LSH key size, bits
  int lsh_multi_probe = 0;      // LSH multi-probe level
  int lsh_neighbours = 4;       // LSH: nearest stored features per query feature that vote
  int lsh_seed = 0;             // LSH: seeds the hash tables' key bits
  int candidates = 10;          // templates re-scored exactly after LSH voting (and checked geometrically)
  bool geometric_check = false;   // RANSAC fundamental-matrix inliers replace the match count
  double ransac_threshold = 3.0;  // RANSAC distance to the epipolar line, pixels

  template <class V>
  void visit(V& v) {
    v("nfeatures", nfeatures, "features kept per frame");
    v("scale_factor", scale_factor, "pyramid scale between levels, > 1");
    v("nlevels", nlevels, "pyramid levels");
    v("fast_threshold", fast_threshold, "FAST threshold, grey levels");
    v("edge_threshold", edge_threshold, "border without features, pixels");
    v("patch_size", patch_size, "BRIEF patch side, pixels");
    v("upscale", upscale, "resize factor before detection, >= 1");
    v("ratio", ratio, "Lowe ratio, 1 = off");
    v("mutual", mutual, "require mutual nearest neighbours");
    v("max_hamming", max_hamming, "match distance cap, bits");
    v("match_threshold", match_threshold, "distance threshold, [0, 1]");
    v("index", index, "store search: lsh or brute_force");
    v("lsh_tables", lsh_tables, "LSH hash tables");
    v("lsh_key_bits", lsh_key_bits, "LSH key size, bits");
    v("lsh_multi_probe", lsh_multi_probe, "LSH multi-probe level");
    v("lsh_neighbours", lsh_neighbours, "LSH neighbours voting per query feature");
    v("lsh_seed", lsh_seed, "LSH hash-table seed, >= 0");
    v("candidates", candidates, "templates re-scored exactly");
    v("geometric_check", geometric_check, "RANSAC fundamental-matrix inliers");
    v("ransac_threshold", ransac_threshold, "RANSAC threshold, pixels");
  }
  void check(const std::string& where) const;
  FeatureMatching comparison() const;
};

class Orb : public Descriptor {
 public:
  explicit Orb(const OrbOptions& options);
  std::string name() const override { return "orb"; }
  Json options() const override { return optionsToJson(options_); }
  /// Any non-empty size: a frame too small for the patch gives an empty set.
  void checkImageSize(cv::Size size) const override;
  DescriptorValue compute(const cv::Mat& image) const override { return computeFeatures(image); }
  Comparison comparison() const override { return options_.comparison(); }
  double matchThreshold() const override { return options_.match_threshold; }
  std::vector<std::string> matchingKeys() const override {
    return {"ratio",          "mutual",         "max_hamming",     "match_threshold", "index",
            "lsh_tables",     "lsh_key_bits",   "lsh_multi_probe", "lsh_neighbours",  "lsh_seed",
            "candidates",     "geometric_check", "ransac_threshold"};
  }
  std::string thresholdKey() const override { return "match_threshold"; }
  std::vector<Stage> stages(const cv::Mat& image) const override;

  /// Keypoints in the input image's pixel coordinates (divided by upscale)
  /// and their descriptors; an empty set when no feature is found.
  FeatureSet computeFeatures(const cv::Mat& image) const;
  const OrbOptions& orbOptions() const { return options_; }

 private:
  OrbOptions options_;
};

}  // namespace ratvision::descriptors
