#include "datasets/image_file.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <new>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "common/error.h"

namespace ratvision::datasets {
namespace {

using Bytes = std::vector<uint8_t>;

[[noreturn]] void corrupt(const std::string& name, const std::string& why) {
  throwInput(name + ": cannot decode image: " + why);
}

void checkPixels(const std::string& name, uint64_t width, uint64_t height, size_t max_pixels) {
  const uint64_t pixels = width * height;  // both below 2^32: no overflow
  if (pixels > max_pixels) {
    throwInput(name + ": image is " + std::to_string(width) + "x" + std::to_string(height) + " (" +
               std::to_string(pixels) + " pixels), more than the limit of " +
               std::to_string(max_pixels) + " pixels");
  }
}

[[noreturn]] void not8Bit(const std::string& name, const std::string& what) {
  throwInput(name + ": only 8-bit images are supported, this one has " + what);
}

uint32_t be16(const uint8_t* p) { return (uint32_t{p[0]} << 8) | p[1]; }
uint32_t be32(const uint8_t* p) { return (be16(p) << 16) | be16(p + 2); }
uint32_t le16(const uint8_t* p) { return (uint32_t{p[1]} << 8) | p[0]; }
uint32_t le32(const uint8_t* p) { return (le16(p + 2) << 16) | le16(p); }

std::string at(size_t pos) { return " at byte " + std::to_string(pos); }

// CRC-32 of PNG chunks (ISO 3309, polynomial 0xEDB88320, reflected).
uint32_t crc32(const uint8_t* data, size_t n) {
  static const std::array<uint32_t, 256> table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  uint32_t c = 0xFFFFFFFFu;
  for (size_t i = 0; i < n; ++i) c = table[(c ^ data[i]) & 0xFF] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

// Signature, then chunks of length, type, data, CRC: IHDR first, IEND last.
void checkPng(const Bytes& b, const std::string& name, size_t max_pixels) {
  size_t pos = 8;
  bool has_idat = false;
  for (bool first = true;; first = false) {
    if (b.size() - pos < 12) corrupt(name, "PNG is truncated" + at(pos) + " (no IEND chunk)");
    const uint32_t length = be32(&b[pos]);
    if (length > b.size() - pos - 12) {
      corrupt(name, "PNG chunk" + at(pos) + " runs past the end of the file");
    }
    const uint8_t* type = &b[pos + 4];
    const uint8_t* data = type + 4;
    if (crc32(type, size_t{length} + 4) != be32(data + length)) {
      corrupt(name, "PNG chunk" + at(pos) + " has a wrong CRC");
    }
    const bool ihdr = std::memcmp(type, "IHDR", 4) == 0;
    if (first != ihdr || (ihdr && length != 13)) corrupt(name, "PNG does not start with one IHDR chunk");
    if (ihdr) {
      const uint32_t width = be32(data), height = be32(data + 4);
      if (width == 0 || height == 0) corrupt(name, "PNG header gives a zero size");
      checkPixels(name, width, height, max_pixels);
      if (data[8] > 8) not8Bit(name, std::to_string(data[8]) + "-bit samples");
    }
    if (std::memcmp(type, "IDAT", 4) == 0) has_idat = true;
    if (std::memcmp(type, "IEND", 4) == 0) break;
    pos += size_t{length} + 12;
  }
  if (!has_idat) corrupt(name, "PNG has no image data (IDAT chunk)");
}

// After the marker at b[pos - 2 .. pos - 1]: the segment's length, checked
// against the file. Returns the position after the segment.
size_t skipJpegSegment(const Bytes& b, const std::string& name, size_t pos) {
  if (b.size() - pos < 2) corrupt(name, "JPEG is truncated" + at(pos));
  const uint32_t length = be16(&b[pos]);
  if (length < 2 || length > b.size() - pos) {
    corrupt(name, "JPEG segment" + at(pos - 2) + " runs past the end of the file");
  }
  return pos + length;
}

// Marker segments from SOI to the first SOS (the frame header gives size and
// precision), then entropy-coded data, where 0xFF is followed only by 0x00
// (stuffing) or a restart marker; any other marker is a segment between
// scans (progressive files) until EOI.
void checkJpeg(const Bytes& b, const std::string& name, size_t max_pixels) {
  size_t pos = 2;
  bool has_frame = false;
  while (true) {
    if (pos >= b.size()) corrupt(name, "JPEG is truncated" + at(pos) + " (no image data)");
    if (b[pos] != 0xFF) corrupt(name, "JPEG has no marker" + at(pos));
    while (pos < b.size() && b[pos] == 0xFF) ++pos;  // fill bytes
    if (pos >= b.size()) corrupt(name, "JPEG is truncated" + at(pos));
    const uint8_t marker = b[pos++];
    if (marker == 0xD9) corrupt(name, "JPEG ends" + at(pos - 2) + " before its image data");
    if (marker == 0x00 || marker == 0xD8 || (marker >= 0xD0 && marker <= 0xD7)) {
      corrupt(name, "JPEG has an unexpected marker" + at(pos - 2));
    }
    const size_t end = skipJpegSegment(b, name, pos);
    const bool sof = marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 &&
                     marker != 0xCC;
    if (sof) {
      if (end - pos < 8) corrupt(name, "JPEG frame header" + at(pos - 2) + " is too short");
      const uint32_t height = be16(&b[pos + 3]), width = be16(&b[pos + 5]);
      if (width == 0 || height == 0) corrupt(name, "JPEG frame header gives a zero size");
      checkPixels(name, width, height, max_pixels);
      if (b[pos + 2] != 8) not8Bit(name, std::to_string(b[pos + 2]) + "-bit samples");
      has_frame = true;
    }
    pos = end;
    if (marker == 0xDA) break;  // SOS: entropy-coded data follows
  }
  if (!has_frame) corrupt(name, "JPEG has a scan but no frame header");
  while (true) {
    auto ff = std::find(b.begin() + static_cast<std::ptrdiff_t>(pos), b.end(), uint8_t{0xFF});
    pos = static_cast<size_t>(ff - b.begin()) + 1;
    while (pos < b.size() && b[pos] == 0xFF) ++pos;
    if (pos >= b.size()) corrupt(name, "JPEG is truncated (no end-of-image marker)");
    const uint8_t marker = b[pos++];
    if (marker == 0x00 || (marker >= 0xD0 && marker <= 0xD7)) continue;
    if (marker == 0xD9) return;
    if (marker == 0xD8) corrupt(name, "JPEG has an unexpected marker" + at(pos - 2));
    pos = skipJpegSegment(b, name, pos);
  }
}

// File header, then a core (12-byte) or info (40+ byte) header, a palette
// for up to 8 bits per pixel, and for uncompressed files the pixel rows.
void checkBmp(const Bytes& b, const std::string& name, size_t max_pixels) {
  if (b.size() < 18) corrupt(name, "BMP header is truncated");
  const uint64_t data_offset = le32(&b[10]);
  const uint32_t header = le32(&b[14]);
  if (header != 12 && header < 40) corrupt(name, "BMP header size " + std::to_string(header) + " is not valid");
  if (header > b.size() - 14) corrupt(name, "BMP header is truncated");
  int64_t width, height;
  uint32_t bits, compression = 0, colours = 0;
  if (header == 12) {
    width = le16(&b[18]);
    height = le16(&b[20]);
    bits = le16(&b[24]);
  } else {
    width = static_cast<int32_t>(le32(&b[18]));
    height = static_cast<int32_t>(le32(&b[22]));  // negative: rows top-down
    bits = le16(&b[28]);
    compression = le32(&b[30]);
    colours = le32(&b[46]);
  }
  if (height < 0) height = -height;
  if (width <= 0 || height == 0) corrupt(name, "BMP header gives a zero or negative size");
  checkPixels(name, static_cast<uint64_t>(width), static_cast<uint64_t>(height), max_pixels);
  if (bits != 1 && bits != 4 && bits != 8 && bits != 16 && bits != 24 && bits != 32) {
    corrupt(name, "BMP has " + std::to_string(bits) + " bits per pixel");
  }
  // 0 plain, 1 RLE8, 2 RLE4, 3 bit fields: what OpenCV reads.
  if (compression > 3 || (compression == 1 && bits != 8) || (compression == 2 && bits != 4)) {
    corrupt(name, "BMP compression " + std::to_string(compression) + " with " + std::to_string(bits) +
                      " bits per pixel is not supported");
  }
  if (bits <= 8) {
    const uint64_t entries = colours ? colours : (1u << bits);
    if (entries > (1u << bits)) corrupt(name, "BMP palette has " + std::to_string(entries) + " colours");
    if (14 + header + entries * (header == 12 ? 3 : 4) > b.size()) corrupt(name, "BMP palette is truncated");
  }
  if (compression == 0 || compression == 3) {  // plain rows, or rows with bit-field masks
    const uint64_t row = (static_cast<uint64_t>(width) * bits + 31) / 32 * 4;
    // row * height > available, without overflow
    if (data_offset > b.size() || row > (b.size() - data_offset) / static_cast<uint64_t>(height)) {
      corrupt(name, "BMP pixel data is truncated");
    }
  }
}

bool pnmSpace(uint8_t c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f'; }

// One header number after whitespace and # comments; capped at 2^31 so that
// sizes computed from it cannot overflow.
uint64_t pnmNumber(const Bytes& b, const std::string& name, size_t& pos) {
  const size_t start = pos;
  while (pos < b.size() && (pnmSpace(b[pos]) || b[pos] == '#')) {
    if (b[pos] == '#') {
      while (pos < b.size() && b[pos] != '\n') ++pos;
    } else {
      ++pos;
    }
  }
  if (pos == start || pos >= b.size() || b[pos] < '0' || b[pos] > '9') {
    corrupt(name, "PNM header is truncated or not valid" + at(pos));
  }
  uint64_t value = 0;
  for (; pos < b.size() && b[pos] >= '0' && b[pos] <= '9'; ++pos) {
    value = std::min<uint64_t>(value * 10 + (b[pos] - '0'), uint64_t{1} << 31);
  }
  return value;
}

// P1..P6 header: width, height and (except bitmaps) the largest sample
// value; then the pixel data must be complete: enough bytes for the binary
// kinds (P4, P5, P6), enough decimal numbers for the ASCII ones.
void checkPnm(const Bytes& b, const std::string& name, size_t max_pixels) {
  const char kind = static_cast<char>(b[1]);
  size_t pos = 2;
  const uint64_t width = pnmNumber(b, name, pos);
  const uint64_t height = pnmNumber(b, name, pos);
  const bool bitmap = kind == '1' || kind == '4';
  const uint64_t max_value = bitmap ? 1 : pnmNumber(b, name, pos);
  if (width == 0 || height == 0) corrupt(name, "PNM header gives a zero size");
  checkPixels(name, width, height, max_pixels);
  if (max_value == 0 || max_value > 65535) corrupt(name, "PNM largest sample value " + std::to_string(max_value) + " is not valid");
  if (max_value > 255) not8Bit(name, "16-bit samples");
  if (kind < '4') {  // ASCII: whitespace-separated decimal samples, enough of them
    uint64_t samples = 0;
    for (size_t i = pos; i < b.size(); ++i) {
      const bool digit = b[i] >= '0' && b[i] <= '9';
      if (!digit && !pnmSpace(b[i])) corrupt(name, "PNM sample data has a byte that is not a digit" + at(i));
      if (digit && !(b[i - 1] >= '0' && b[i - 1] <= '9')) ++samples;
    }
    if (samples < width * height * (kind == '3' ? 3 : 1)) corrupt(name, "PNM pixel data is truncated");
    return;
  }
  if (pos >= b.size() || !pnmSpace(b[pos])) corrupt(name, "PNM header is truncated");
  ++pos;
  const uint64_t row = kind == '4' ? (width + 7) / 8 : width * (kind == '6' ? 3 : 1);
  if (row > (b.size() - pos) / height) corrupt(name, "PNM pixel data is truncated");
}

// Only the first directory's width and height; the rest is left to libtiff.
void checkTiff(const Bytes& b, const std::string& name, size_t max_pixels) {
  if (b.size() < 8) corrupt(name, "TIFF header is truncated");
  const bool le = b[0] == 'I';
  auto u16 = [&](size_t p) { return le ? le16(&b[p]) : be16(&b[p]); };
  auto u32 = [&](size_t p) { return le ? le32(&b[p]) : be32(&b[p]); };
  const size_t dir = u32(4);
  if (dir > b.size() - 2) corrupt(name, "TIFF directory offset is beyond the end of the file");
  const size_t entries = u16(dir);
  if (entries * 12 > b.size() - dir - 2) corrupt(name, "TIFF directory runs past the end of the file");
  uint64_t width = 0, height = 0;
  for (size_t e = dir + 2; e < dir + 2 + entries * 12; e += 12) {
    const uint32_t tag = u16(e), type = u16(e + 2);
    const uint64_t value = type == 3 ? u16(e + 8) : type == 4 ? u32(e + 8) : 0;
    if (tag == 256) width = value;
    if (tag == 257) height = value;
  }
  checkPixels(name, width, height, max_pixels);
}

enum class Format { kPng, kJpeg, kBmp, kPnm, kTiff, kUnknown };

Format formatOf(const Bytes& b) {
  auto starts = [&](const char* magic, size_t n) {
    return b.size() >= n && std::memcmp(b.data(), magic, n) == 0;
  };
  if (starts("\x89PNG\r\n\x1a\n", 8)) return Format::kPng;
  if (starts("\xFF\xD8\xFF", 3)) return Format::kJpeg;
  if (starts("BM", 2)) return Format::kBmp;
  if (b.size() >= 3 && b[0] == 'P' && b[1] >= '1' && b[1] <= '6' && pnmSpace(b[2])) return Format::kPnm;
  if (starts("II*\0", 4) || starts("MM\0*", 4)) return Format::kTiff;
  return Format::kUnknown;
}

Bytes readBytes(const std::filesystem::path& path, const std::string& name, size_t max_pixels) {
  std::error_code ec;
  const uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) throwInput(name + ": cannot read image: " + ec.message());
  // Even uncompressed 32-bit pixels take 4 bytes; a far larger file is not an
  // image we accept (and imdecode takes at most INT_MAX bytes).
  const uintmax_t kIntMax = std::numeric_limits<int>::max();
  const uintmax_t limit =
      max_pixels > kIntMax / 8 ? kIntMax : std::min(kIntMax, uintmax_t{max_pixels} * 8 + (1u << 20));
  if (size > limit) {
    throwInput(name + ": file is " + std::to_string(size) + " bytes, too large for an image of at most " +
               std::to_string(max_pixels) + " pixels");
  }
  if (size == 0) corrupt(name, "the file is empty");
  Bytes bytes(static_cast<size_t>(size));
  std::ifstream in(path, std::ios::binary);
  if (!in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()))) {
    throwInput(name + ": cannot read image");
  }
  return bytes;
}

}  // namespace

cv::Mat readImage(const std::filesystem::path& path, size_t max_pixels) {
  const std::string name = path.string();
  const Bytes bytes = readBytes(path, name, max_pixels);
  switch (formatOf(bytes)) {
    case Format::kPng: checkPng(bytes, name, max_pixels); break;
    case Format::kJpeg: checkJpeg(bytes, name, max_pixels); break;
    case Format::kBmp: checkBmp(bytes, name, max_pixels); break;
    case Format::kPnm: checkPnm(bytes, name, max_pixels); break;
    case Format::kTiff: checkTiff(bytes, name, max_pixels); break;
    case Format::kUnknown: corrupt(name, "not a PNG, JPEG, BMP, PGM/PPM or TIFF file");
  }
  cv::Mat image;
  try {
    const cv::Mat buffer(1, static_cast<int>(bytes.size()), CV_8U, const_cast<uint8_t*>(bytes.data()));
    image = cv::imdecode(buffer, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception&) {
    corrupt(name, "the decoder failed");
  } catch (const std::bad_alloc&) {
    corrupt(name, "not enough memory");
  }
  if (image.empty()) corrupt(name, "the decoder failed");
  checkPixels(name, static_cast<uint64_t>(image.cols), static_cast<uint64_t>(image.rows), max_pixels);
  if (image.depth() != CV_8U) {
    not8Bit(name, image.depth() == CV_16U || image.depth() == CV_16S ? "16-bit samples" : "32-bit or float samples");
  }
  if (image.channels() == 4) {
    cv::Mat bgr(image.rows, image.cols, CV_8UC3);
    const int from_to[] = {0, 0, 1, 1, 2, 2};
    cv::mixChannels(&image, 1, &bgr, 1, from_to, 3);
    return bgr;
  }
  if (image.channels() != 1 && image.channels() != 3) {
    corrupt(name, "the image has " + std::to_string(image.channels()) + " channels");
  }
  return image;
}

}  // namespace ratvision::datasets
