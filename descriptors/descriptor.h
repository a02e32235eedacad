#pragma once

#include <memory>
#include <string>
#include <variant>
#include <vector>

#include <opencv2/core.hpp>

#include "common/options.h"

namespace ratvision::descriptors {

/// A dense descriptor: rows x cols cells, row-major (cell (y, x) at
/// values[y * cols + x]), as OpenRatSLAM lays out its visual templates.
struct DenseDescriptor {
  int rows = 0;
  int cols = 0;
  std::vector<double> values;
};

/// A set of binary features (ORB): keypoints and one 32-byte row each
/// (CV_8U). An empty set is a valid descriptor.
struct FeatureSet {
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;  // N x 32, CV_8U
};

using DescriptorValue = std::variant<DenseDescriptor, FeatureSet>;

/// How dense descriptors are compared: RatSLAM's shifted sum of absolute
/// differences over columns (matching/template_store.h). With shift 0 and
/// `total` it is the plain L1 distance.
struct ShiftedSad {
  int shift = 0;           // columns shifted each way (non-panoramic)
  int step = 1;            // shift step, columns
  bool panoramic = false;  // compare at every circular shift instead
  double value_max = 1.0;  // upper end of the cell values, for 8-bit quantisation
  bool total = false;      // error is the sum of absolute differences, not their mean
  bool mean_gate = true;   // learning mode skips templates whose mean differs by > threshold + 0.005
  bool full_overlap = false;  // non-panoramic: compare the whole overlap of each shift (X - |shift|
                              // columns, Yu et al. 2020 eq. 3), not the central X - 2s columns
  int rows = 0;            // template rows, cells
  int cols = 0;            // template columns, cells
};

/// How feature sets are compared (matching/feature_store.h).
struct FeatureMatching {
  double ratio = 0.8;           // Lowe ratio: best / second-best Hamming distance below this
  bool mutual = true;           // also require the match to be mutual (cross-check)
  int max_hamming = 64;         // a nearest neighbour further than this is no match, bits
  std::string index = "lsh";    // store search: "lsh" (OpenCV FLANN LSH tables) or "brute_force"
  int lsh_tables = 4;           // LSH hash tables (defaults measured in docs/descriptors-orb.md)
  int lsh_key_bits = 12;        // LSH key size, bits
  int lsh_multi_probe = 0;      // LSH multi-probe level
  int lsh_neighbours = 4;       // LSH: nearest stored features per query feature that vote
  int lsh_seed = 0;             // LSH: seeds the hash tables' key bits (same seed, same results)
  int candidates = 10;          // templates re-scored exactly after LSH voting
  bool geometric_check = false; // RANSAC fundamental-matrix inliers on the candidates
  double ransac_threshold = 3.0;  // pixels
  /// Throws a config error naming the key and its valid range.
  void check(const std::string& where) const;
};

/// How a descriptor wants to be compared (as OpenCV's defaultNorm()).
using Comparison = std::variant<ShiftedSad, FeatureMatching>;

/// Rules of learning mode that some published methods add (Prasser et al.
/// 2004): both off by default.
struct LearningRules {
  int expectation_window = 0;  // > 0: templates further than this from the previous best are suppressed
};

/// One intermediate stage of a descriptor, for `ratvision describe`.
struct Stage {
  std::string name;
  cv::Mat image;  // 8-bit grey or BGR, for display
};

/// An image descriptor, created by name from JSON options.
class Descriptor {
 public:
  virtual ~Descriptor() = default;
  virtual std::string name() const = 0;
  /// Every option, resolved (defaults filled in), as written to results.json.
  virtual Json options() const = 0;
  /// Throws a config error naming the option when images of this size do
  /// not fit the options (e.g. a crop box outside the image).
  virtual void checkImageSize(cv::Size size) const = 0;
  /// The descriptor of one 8-bit grey or BGR image.
  virtual DescriptorValue compute(const cv::Mat& image) const = 0;
  virtual Comparison comparison() const = 0;
  /// The match threshold of the options (learning mode, and the operating
  /// point reported in retrieval mode).
  virtual double matchThreshold() const = 0;
  virtual LearningRules learningRules() const { return {}; }
  /// The option keys that change only how values are compared and learnt
  /// (comparison(), matchThreshold(), learningRules(), isBlank()), never
  /// compute(): runs that differ only in them share their descriptor values
  /// (Descriptors.MatchingKeysLeaveTheValuesAlone checks it).
  virtual std::vector<std::string> matchingKeys() const = 0;
  /// The key of matchThreshold(), one of matchingKeys(); retrieval does not
  /// depend on it.
  virtual std::string thresholdKey() const = 0;
  /// Whether a value carries no visual input (e.g. all complex cells near
  /// zero): such frames go to a reserved template and never claim a loop.
  virtual bool isBlank(const DescriptorValue& /*value*/) const { return false; }
  /// The intermediate stages of computing one image, for display.
  virtual std::vector<Stage> stages(const cv::Mat& image) const = 0;

  /// Creates a descriptor by name ("intensity_profile", "ft_profile",
  /// "gabor_grid", "orb"); throws a config error listing the valid names.
  /// `where` names the config file or preset that set the options (Preset::
  /// where); when given, it prefixes every error: "my.json: orb: key ...".
  static std::unique_ptr<Descriptor> create(const std::string& name, const Json& options,
                                            const std::string& where = "");
  static std::vector<std::string> names();
};

/// A descriptor value as JSON: dense {shape, values}; features {keypoints,
/// descriptors as hex strings}.
Json valueToJson(const DescriptorValue& value);

}  // namespace ratvision::descriptors
