#pragma once

// 8-bit shifted-SAD kernels of the fast path. Every template is a
// column-major byte block; the comparison at offset o is one contiguous
// run: sum_i |query[i] - tmpl[o * offset_bytes + i]| for i < length.

#include <cstddef>
#include <cstdint>

namespace ratvision::matching {

struct SadBatch {
  const uint8_t* query = nullptr;      // the compared run of the query (padded to 32 bytes)
  const uint8_t* templates = nullptr;  // first template's block
  size_t stride = 0;                   // bytes from one template block to the next
  int num_offsets = 1;                 // offsets 0 .. num_offsets - 1
  int offset_bytes = 0;                // bytes between consecutive offsets
  int length = 0;                      // compared bytes per offset
};

/// For templates [0, count): the lowest SAD over offsets (ties: lowest offset)
/// into best_sum, and its offset index into best_offset. Reads up to 31 bytes
/// past each compared run, so the template buffer needs 32 bytes of padding.
void sadBestScalar(const SadBatch& batch, size_t count, uint32_t* best_sum, int32_t* best_offset);
void sadBestAvx2(const SadBatch& batch, size_t count, uint32_t* best_sum, int32_t* best_offset);

/// Whether this CPU runs the AVX2 kernel.
bool cpuHasAvx2();

}  // namespace ratvision::matching
