#include "matching/sad_kernels.h"

#include <cstdlib>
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
    case SadKernel::kAvx512: return sadBestAvx512(batch, count, best_sum, best_offset);
  }
}

}  // namespace ratvision::matching
