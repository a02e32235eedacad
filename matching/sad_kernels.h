#pragma once

// 8-bit shifted-SAD kernels of the fast path. Every template is a
// column-major byte block; the comparison at offset o is one contiguous
// run: sum_i |query[i] - tmpl[o * offset_bytes + i]| for i < length.
// The kernels only filter: the store re-scores every template whose 8-bit
// bound could change a decision with the exact formula.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace ratvision::matching {

struct SadBatch {
  const uint8_t* query = nullptr;      // the compared run of the query (padded to 32 bytes)
  const uint8_t* templates = nullptr;  // first template's block
  size_t stride = 0;                   // bytes from one template block to the next
  int num_offsets = 1;                 // offsets 0 .. num_offsets - 1
  int offset_bytes = 0;                // bytes between consecutive offsets
  int length = 0;                      // compared bytes per offset
};

/// Offsets per batch are at most 2^kOffsetKeyBits (the AVX-512 kernel packs
/// the offset into the low bits of a 64-bit key); sadBest checks it.
constexpr int kOffsetKeyBits = 16;
constexpr int kMaxSadOffsets = 1 << kOffsetKeyBits;

/// The implementations of one contract: for templates [0, count), the lowest
/// SAD over offsets (ties: lowest offset) into best_sum, and its offset index
/// into best_offset. `kPortable` is plain C++; the AVX2 kernel reads up to 31
/// bytes past each compared run, so buffers carry 32 bytes of padding.
enum class SadKernel {
  kPortable,  // any CPU
  kAvx2,      // x86-64 with AVX2
  kAvx512,    // x86-64 with AVX-512 F and BW
};
std::string toString(SadKernel kernel);  // "portable", "avx2", "avx512"
/// Whether this CPU runs the kernel.
bool cpuSupports(SadKernel kernel);
/// The kernels this CPU runs, portable first.
std::vector<SadKernel> supportedSadKernels();
/// The fastest kernel this CPU runs.
SadKernel fastestSadKernel();

/// Runs a kernel; throws an internal error when the CPU lacks it or the
/// batch has no offsets or more than kMaxSadOffsets.
void sadBest(SadKernel kernel, const SadBatch& batch, size_t count, uint32_t* best_sum,
             int32_t* best_offset);

// The kernels themselves (call through sadBest, which checks the CPU).
void sadBestPortable(const SadBatch& batch, size_t count, uint32_t* best_sum, int32_t* best_offset);
void sadBestAvx2(const SadBatch& batch, size_t count, uint32_t* best_sum, int32_t* best_offset);
void sadBestAvx512(const SadBatch& batch, size_t count, uint32_t* best_sum, int32_t* best_offset);

}  // namespace ratvision::matching
