#include "matching/sad_kernels.h"

#include <cstdlib>

namespace ratvision::matching {

void sadBestScalar(const SadBatch& b, size_t count, uint32_t* best_sum, int32_t* best_offset) {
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

bool cpuHasAvx2() {
#if defined(__x86_64__) || defined(__i386__)
  return __builtin_cpu_supports("avx2");
#else
  return false;
#endif
}

}  // namespace ratvision::matching
