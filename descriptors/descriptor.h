#pragma once

#include <memory>
#include <string>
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

/// How two descriptors of one kind are compared: RatSLAM's shifted sum of
/// absolute differences over columns (see matching/store.h).
struct ShiftedSad {
  int shift = 0;           // columns shifted each way (non-panoramic)
  int step = 1;            // shift step, columns
  bool panoramic = false;  // compare at every circular shift instead
  double value_max = 1.0;  // upper end of the cell values, for 8-bit quantisation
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
  virtual DenseDescriptor compute(const cv::Mat& image) const = 0;
  virtual ShiftedSad comparison() const = 0;
  /// The match threshold of the options (learning mode, and the operating
  /// point reported in retrieval mode).
  virtual double matchThreshold() const = 0;

  /// Creates a descriptor by name ("intensity_profile"); throws a config
  /// error listing the valid names for an unknown one.
  static std::unique_ptr<Descriptor> create(const std::string& name, const Json& options);
  static std::vector<std::string> names();
};

}  // namespace ratvision::descriptors
