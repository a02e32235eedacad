#pragma once

#include <cstddef>
#include <filesystem>

#include <opencv2/core.hpp>

namespace ratvision::datasets {

/// Largest image accepted by default, in pixels: 25 megapixels (5000x5000)
/// is far above what the descriptors downsample from, and bounds one decoded
/// frame to 75 MB of BGR, so a corrupt or hostile header cannot exhaust memory.
constexpr size_t kDefaultMaxPixels = 25'000'000;

/// Reads an 8-bit PNG, JPEG, BMP, PGM/PPM or TIFF file as BGR or grey (a
/// 4-channel image loses its alpha; grey stays 1 channel). The file is checked
/// before decoding so that the decoders never see a truncated or structurally
/// corrupt file. Throws an input error naming the file when it cannot be read,
/// is not one of these formats, is truncated or corrupt ("cannot decode
/// image: <why>"), is not 8-bit, or has more than max_pixels pixels (taken
/// from the header before decoding, so a huge image is never allocated).
cv::Mat readImage(const std::filesystem::path& path, size_t max_pixels = kDefaultMaxPixels);

}  // namespace ratvision::datasets
