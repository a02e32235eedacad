#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "datasets/image_file.h"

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
  /// Where frame i comes from, for messages that must name its folder or
  /// file: an image's full path, "VIDEO: frame i"; frameName by default.
  virtual std::string frameLocation(size_t i) const { return frameName(i); }
  /// Where the frames come from, for results.json.
  virtual std::string source() const = 0;
};

/// Images (png, jpg, jpeg, pgm, ppm, bmp, tif) of a folder in natural sort
/// order ("img2" before "img10"; names that are all integers sort by value, as
/// VPR-Bench's int(stem) does: docs/ground-truth.md), each read with readImage(path, max_pixels)
/// when asked for. Throws an input error when the folder is missing, cannot
/// be listed or has no images, or when an entry's status cannot be read (a
/// symlink loop or a dangling symlink), naming that entry.
std::unique_ptr<Sequence> openImageFolder(const std::filesystem::path& dir,
                                          size_t max_pixels = kDefaultMaxPixels);

/// A video file read with OpenCV's VideoCapture (the FFmpeg backend when
/// present). Throws an input error naming the file when it is not a video
/// or its frames have more than max_pixels pixels.
std::unique_ptr<Sequence> openVideo(const std::filesystem::path& path,
                                    size_t max_pixels = kDefaultMaxPixels);

/// Plays `first` then `second` as one sequence (frame first.size() + i is
/// frame i of `second`).
std::unique_ptr<Sequence> concatenate(std::unique_ptr<Sequence> first,
                                      std::unique_ptr<Sequence> second);

/// Frames [begin, end) of `inner` as a sequence of end - begin frames
/// (frame i is frame begin + i of inner; names and locations are inner's).
/// Throws a config error naming the range unless begin < end <= size.
std::unique_ptr<Sequence> frameRange(std::unique_ptr<Sequence> inner, size_t begin, size_t end);

/// Natural "human" order of file names: digit runs compare by value.
bool naturalLess(const std::string& a, const std::string& b);

}  // namespace ratvision::datasets
