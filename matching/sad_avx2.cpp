// Compiled with -mavx2; called only after cpuSupports(kAvx2). Uses no inline code
// from headers other than the intrinsics, so no AVX2 instructions leak into
// functions shared with other translation units.
#include <immintrin.h>

#include "matching/sad_kernels.h"

namespace ratvision::matching {
namespace {

alignas(32) const uint8_t kMaskBytes[64] = {
    0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff,
    0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff,
    0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
    0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};

inline uint32_t horizontalSum(__m256i v) {
  __m128i s = _mm_add_epi64(_mm256_castsi256_si128(v), _mm256_extracti128_si256(v, 1));
  s = _mm_add_epi64(s, _mm_unpackhi_epi64(s, s));
  return static_cast<uint32_t>(_mm_cvtsi128_si64(s));
}

}  // namespace

void sadBestAvx2(const SadBatch& b, size_t count, uint32_t* best_sum, int32_t* best_offset) {
  const int full = b.length / 32;
  const int tail = b.length % 32;
  // Tail chunk: the first `tail` bytes count, the rest is masked to zero on
  // both sides so it adds nothing.
  const __m256i mask = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(kMaskBytes + 32 - tail));
  const __m256i q_tail =
      tail ? _mm256_and_si256(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(b.query + 32 * full)), mask)
           : _mm256_setzero_si256();
  for (size_t e = 0; e < count; ++e) {
    const uint8_t* t = b.templates + e * b.stride;
    uint32_t best = UINT32_MAX;
    int32_t best_o = 0;
    int o = 0;
    // Four offsets at a time share each query load.
    for (; o + 4 <= b.num_offsets; o += 4) {
      const uint8_t* p0 = t + static_cast<size_t>(o) * b.offset_bytes;
      const uint8_t* p1 = p0 + b.offset_bytes;
      const uint8_t* p2 = p1 + b.offset_bytes;
      const uint8_t* p3 = p2 + b.offset_bytes;
      __m256i a0 = _mm256_setzero_si256(), a1 = a0, a2 = a0, a3 = a0;
      for (int c = 0; c < full; ++c) {
        const __m256i q = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(b.query + 32 * c));
        a0 = _mm256_add_epi64(a0, _mm256_sad_epu8(q, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p0 + 32 * c))));
        a1 = _mm256_add_epi64(a1, _mm256_sad_epu8(q, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p1 + 32 * c))));
        a2 = _mm256_add_epi64(a2, _mm256_sad_epu8(q, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p2 + 32 * c))));
        a3 = _mm256_add_epi64(a3, _mm256_sad_epu8(q, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p3 + 32 * c))));
      }
      if (tail) {
        const int c = 32 * full;
        a0 = _mm256_add_epi64(a0, _mm256_sad_epu8(q_tail, _mm256_and_si256(mask, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p0 + c)))));
        a1 = _mm256_add_epi64(a1, _mm256_sad_epu8(q_tail, _mm256_and_si256(mask, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p1 + c)))));
        a2 = _mm256_add_epi64(a2, _mm256_sad_epu8(q_tail, _mm256_and_si256(mask, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p2 + c)))));
        a3 = _mm256_add_epi64(a3, _mm256_sad_epu8(q_tail, _mm256_and_si256(mask, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p3 + c)))));
      }
      const uint32_t s[4] = {horizontalSum(a0), horizontalSum(a1), horizontalSum(a2), horizontalSum(a3)};
      for (int k = 0; k < 4; ++k) {
        if (s[k] < best) {
          best = s[k];
          best_o = o + k;
        }
      }
    }
    for (; o < b.num_offsets; ++o) {
      const uint8_t* p = t + static_cast<size_t>(o) * b.offset_bytes;
      __m256i a = _mm256_setzero_si256();
      for (int c = 0; c < full; ++c) {
        const __m256i q = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(b.query + 32 * c));
        a = _mm256_add_epi64(a, _mm256_sad_epu8(q, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p + 32 * c))));
      }
      if (tail) {
        a = _mm256_add_epi64(a, _mm256_sad_epu8(q_tail, _mm256_and_si256(mask, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p + 32 * full)))));
      }
      const uint32_t s = horizontalSum(a);
      if (s < best) {
        best = s;
        best_o = o;
      }
    }
    best_sum[e] = best;
    best_offset[e] = best_o;
  }
}

}  // namespace ratvision::matching
