#include "matching/sad_kernels.h"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace ratvision::matching {

void sadBestPortable(const SadBatch& b, size_t count, uint32_t* best_sum, int32_t* best_offset) {
  for (size_t e = 0; e < count; ++e) {
    const uint8_t* t = b.templates + e * b.stride;
    uint32_t best = UINT32_MAX;
    int32_t best_o = 0;
    for (int o = 0; o < b.num_offsets; ++o) {
      const uint8_t* p = t + static_cast<size_t>(o) * b.offset_bytes;
      uint32_t s = 0;
      for (int i = 0; i < b.length; ++i) s += static_cast<uint32_t>(std::abs(b.query[i] - p[i]));
      if (s < best) {
        best = s;
        best_o = o;
      }
    }
    best_sum[e] = best;
    best_offset[e] = best_o;
  }
}

SadChunkPlan::SadChunkPlan(const SadBatch& b) {
  const int last = b.num_offsets - 1;
  const size_t span = static_cast<size_t>(last) * b.offset_bytes + static_cast<size_t>(b.length);
  for (size_t k = 0; 64 * k < span; ++k) {
    const size_t n = std::min<size_t>(64, span - 64 * k);
    span_masks_.push_back(n == 64 ? ~uint64_t{0} : (uint64_t{1} << n) - 1);
  }
  size_t entries = 0;
  for (int o = 0; o < b.num_offsets; o += 4) {
    SadChunkGroup g;
    g.first_offset = o;
    const size_t d0 = static_cast<size_t>(o) * b.offset_bytes;
    const size_t d3 = static_cast<size_t>(std::min(o + 3, last)) * b.offset_bytes;
    g.first_chunk = static_cast<int>(d0 / 64);
    g.end_chunk = static_cast<int>((d3 + b.length + 63) / 64);
    g.first_whole = static_cast<int>((d3 + 63) / 64);
    g.end_whole = static_cast<int>((d0 + b.length) / 64);
    if (g.first_whole >= g.end_whole) g.first_whole = g.end_whole = g.end_chunk;  // none: all masked
    g.first_entry = entries;
    entries += 4 * static_cast<size_t>(g.end_chunk - g.first_chunk);
    groups_.push_back(g);
  }
  query_chunks_.assign(64 * entries + 64, 0);
  align_ = (64 - reinterpret_cast<uintptr_t>(query_chunks_.data()) % 64) % 64;
  masks_.assign(entries, 0);
  uint8_t* chunks = query_chunks_.data() + align_;
  for (const SadChunkGroup& g : groups_)
    for (int k = g.first_chunk; k < g.end_chunk; ++k)
      for (int j = 0; j < 4; ++j) {
        // The run of offset d covers chunk bytes [lo, hi); byte i there is query byte 64k + i - d.
        const long d = static_cast<long>(std::min(g.first_offset + j, last)) * b.offset_bytes;
        const long lo = std::clamp<long>(d - 64L * k, 0, 64);
        const long hi = std::clamp<long>(d + b.length - 64L * k, 0, 64);
        if (lo >= hi) continue;  // the run misses this chunk: zero query, empty mask
        const size_t entry = g.first_entry + 4 * static_cast<size_t>(k - g.first_chunk) + j;
        std::memcpy(chunks + 64 * entry + lo, b.query + (64L * k + lo - d), static_cast<size_t>(hi - lo));
        const uint64_t below_hi = hi == 64 ? ~uint64_t{0} : (uint64_t{1} << hi) - 1;
        masks_[entry] = below_hi & ~((uint64_t{1} << lo) - 1);
      }
}

SadChunkPlanView SadChunkPlan::view() const {
  return {groups_.data(), groups_.size(), query_chunks_.data() + align_, masks_.data(), span_masks_.data()};
}

std::string toString(SadKernel kernel) {
  switch (kernel) {
    case SadKernel::kPortable: return "portable";
    case SadKernel::kAvx2: return "avx2";
    case SadKernel::kAvx512: return "avx512";
  }
  return "unknown";
}

bool cpuSupports(SadKernel kernel) {
  switch (kernel) {
    case SadKernel::kPortable: return true;
#if defined(__x86_64__) || defined(__i386__)
    case SadKernel::kAvx2: return __builtin_cpu_supports("avx2");
    case SadKernel::kAvx512: return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw");
#else
    case SadKernel::kAvx2:
    case SadKernel::kAvx512: return false;
#endif
  }
  return false;
}

std::vector<SadKernel> supportedSadKernels() {
  std::vector<SadKernel> out;
  for (SadKernel k : {SadKernel::kPortable, SadKernel::kAvx2, SadKernel::kAvx512})
    if (cpuSupports(k)) out.push_back(k);
  return out;
}

SadKernel fastestSadKernel() { return supportedSadKernels().back(); }

void sadBest(SadKernel kernel, const SadBatch& batch, size_t count, uint32_t* best_sum,
             int32_t* best_offset) {
  if (!cpuSupports(kernel)) throw std::logic_error("SAD kernel '" + toString(kernel) + "' is not supported by this CPU");
  if (batch.num_offsets < 1 || batch.num_offsets > kMaxSadOffsets)
    throw std::logic_error("SAD batch with " + std::to_string(batch.num_offsets) + " offsets (1 to " +
                           std::to_string(kMaxSadOffsets) + " allowed)");
  switch (kernel) {
    case SadKernel::kPortable: return sadBestPortable(batch, count, best_sum, best_offset);
    case SadKernel::kAvx2: return sadBestAvx2(batch, count, best_sum, best_offset);
    case SadKernel::kAvx512: return sadBestAvx512(batch, SadChunkPlan(batch).view(), count, best_sum, best_offset);
  }
}

}  // namespace ratvision::matching
