#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace ratvision::datasets {

/// An ordered sequence of frames, decoded on demand.
class Sequence {
 public:
  virtual ~Sequence() = default;
  virtual size_t size() const = 0;
  /// Frame i as 8-bit BGR or grey. Throws an input error naming the file
  /// when the frame cannot be decoded.
  virtual cv::Mat frame(size_t i) = 0;
  /// A name for frame i in messages and outputs (its file name, or index).
  virtual std::string frameName(size_t i) const = 0;
  /// Where the frames come from, for results.json.
  virtual std::string source() const = 0;
};

/// Images (png, jpg, jpeg, pgm, ppm, bmp, tif) of a folder in natural sort
/// order ("img2" before "img10"). Throws when the folder is missing or has
/// no images.
std::unique_ptr<Sequence> openImageFolder(const std::filesystem::path& dir);

/// A video file read with OpenCV's VideoCapture.
std::unique_ptr<Sequence> openVideo(const std::filesystem::path& path);

/// Plays `first` then `second` as one sequence (frame first.size() + i is
/// frame i of `second`).
std::unique_ptr<Sequence> concatenate(std::unique_ptr<Sequence> first,
                                      std::unique_ptr<Sequence> second);

/// Natural "human" order of file names: digit runs compare by value.
bool naturalLess(const std::string& a, const std::string& b);

}  // namespace ratvision::datasets
