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
/// bytes past each compared run, so buffers carry 32 bytes of padding; the
/// AVX-512 kernel reads nothing outside the span of a template's runs.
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

/// How the AVX-512 kernel reads a batch, built from it in portable code.
/// The kernel loads each 64-byte chunk of a template block once (chunk k is
/// bytes [64k, 64k + 64) of the span the offsets read) and compares it with
/// the query as each offset sees that chunk: the query's bytes shifted to
/// their place, zero outside the run, with a mask of the run's bytes. The
/// offsets go in groups of four (the last repeated where fewer are left).
struct SadChunkGroup {
  int first_offset = 0;
  int first_chunk = 0, end_chunk = 0;        // chunks [first, end) meet the group's runs
  int first_whole = 0, end_whole = 0;        // chunks every offset of the group compares whole
  size_t first_entry = 0;                    // entry of (first_chunk, offset 0); then 4 per chunk
};
struct SadChunkPlanView {  // plain pointers, so that the kernel needs no inline library code
  const SadChunkGroup* groups = nullptr;
  size_t num_groups = 0;
  const uint8_t* query_chunks = nullptr;   // 64 bytes per entry, 64-byte aligned
  const uint64_t* masks = nullptr;         // per entry: the bytes of the chunk inside the offset's run
  const uint64_t* span_masks = nullptr;    // per chunk: its bytes inside the span (the rest is not read)
};
class SadChunkPlan {
 public:
  explicit SadChunkPlan(const SadBatch& batch);
  SadChunkPlan(const SadChunkPlan&) = delete;  // a copy's buffer would not keep the alignment
  SadChunkPlan& operator=(const SadChunkPlan&) = delete;
  SadChunkPlanView view() const;

 private:
  std::vector<SadChunkGroup> groups_;
  std::vector<uint8_t> query_chunks_;  // with room to align the first entry to 64 bytes
  size_t align_ = 0;
  std::vector<uint64_t> masks_, span_masks_;
};

// The kernels themselves (call through sadBest, which checks the CPU).
void sadBestPortable(const SadBatch& batch, size_t count, uint32_t* best_sum, int32_t* best_offset);
void sadBestAvx2(const SadBatch& batch, size_t count, uint32_t* best_sum, int32_t* best_offset);
void sadBestAvx512(const SadBatch& batch, const SadChunkPlanView& plan, size_t count, uint32_t* best_sum,
                   int32_t* best_offset);

}  // namespace ratvision::matching
