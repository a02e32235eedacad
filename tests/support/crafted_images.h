#pragma once

// Image files crafted byte by byte: PNGs whose header claims any size, with
// valid structure and CRCs, to test the size checks of the readers.

#include <cstdint>
#include <string>

namespace ratvision::testing {

// Bitwise CRC-32, the reference for the table-driven one in the reader.
inline uint32_t referenceCrc(const std::string& bytes) {
  uint32_t c = 0xFFFFFFFFu;
  for (unsigned char b : bytes) {
    c ^= b;
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1)));
  }
  return ~c;
}

/// v as 4 big-endian bytes.
inline std::string be32(uint32_t v) {
  return {static_cast<char>(v >> 24),
          static_cast<char>(v >> 16),
          static_cast<char>(v >> 8),
          static_cast<char>(v)};
}

/// A PNG chunk: length, type, data and its CRC.
inline std::string pngChunk(const std::string& type, const std::string& data) {
  return be32(static_cast<uint32_t>(data.size())) + type + data + be32(referenceCrc(type + data));
}

// An 8-bit grey PNG whose header claims width x height, with the IDAT of a
// 1x1 image: valid structure and CRCs, but tiny.
inline std::string claimedPng(uint32_t width, uint32_t height) {
  const std::string ihdr = be32(width) + be32(height) + std::string("\x08\x00\x00\x00\x00", 5);
  const std::string idat("\x78\x9c\x63\x60\x00\x00\x00\x02\x00\x01", 10);  // zlib of "\0\0"
  return std::string("\x89PNG\r\n\x1a\n", 8) + pngChunk("IHDR", ihdr) + pngChunk("IDAT", idat) +
         pngChunk("IEND", "");
}

}  // namespace ratvision::testing
