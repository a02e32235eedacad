// Compiled with -mavx512f -mavx512bw; called only after cpuSupports(kAvx512).
// Like the AVX2 kernel it uses no inline code from headers other than the
// intrinsics. The tail of a run is read with a masked load, so nothing past
// the run is touched.
#include <immintrin.h>

#include "matching/sad_kernels.h"

namespace ratvision::matching {
namespace {

inline __m512i sadChunk(const uint8_t* q, const uint8_t* p) {
  return _mm512_sad_epu8(_mm512_loadu_si512(q), _mm512_loadu_si512(p));
}

// The sum of the eight 64-bit lanes. The zero-masked extracts avoid GCC 12's
// false -Wmaybe-uninitialized in _mm512_reduce_add_epi64 and the unmasked
// extracts (they start from an undefined vector).
inline uint32_t horizontalSum(__m512i v) {
  const __m256i h = _mm256_add_epi64(_mm512_maskz_extracti64x4_epi64(0xff, v, 0),
                                     _mm512_maskz_extracti64x4_epi64(0xff, v, 1));
  __m128i s = _mm_add_epi64(_mm256_castsi256_si128(h), _mm256_extracti128_si256(h, 1));
  s = _mm_add_epi64(s, _mm_unpackhi_epi64(s, s));
  return static_cast<uint32_t>(_mm_cvtsi128_si64(s));
}

inline __m512i sadTail(__mmask64 m, const uint8_t* q, const uint8_t* p) {
  return _mm512_sad_epu8(_mm512_maskz_loadu_epi8(m, q), _mm512_maskz_loadu_epi8(m, p));
}

}  // namespace

void sadBestAvx512(const SadBatch& b, size_t count, uint32_t* best_sum, int32_t* best_offset) {
  const int full = b.length / 64;
  const int tail = b.length % 64;
  const __mmask64 mask = tail ? (~0ULL >> (64 - tail)) : 0;
  const uint8_t* qt = b.query + 64 * full;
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
      __m512i a0 = _mm512_setzero_si512(), a1 = a0, a2 = a0, a3 = a0;
      for (int c = 0; c < 64 * full; c += 64) {
        const __m512i q = _mm512_loadu_si512(b.query + c);
        a0 = _mm512_add_epi64(a0, _mm512_sad_epu8(q, _mm512_loadu_si512(p0 + c)));
        a1 = _mm512_add_epi64(a1, _mm512_sad_epu8(q, _mm512_loadu_si512(p1 + c)));
        a2 = _mm512_add_epi64(a2, _mm512_sad_epu8(q, _mm512_loadu_si512(p2 + c)));
        a3 = _mm512_add_epi64(a3, _mm512_sad_epu8(q, _mm512_loadu_si512(p3 + c)));
      }
      if (tail) {
        const int c = 64 * full;
        a0 = _mm512_add_epi64(a0, sadTail(mask, qt, p0 + c));
        a1 = _mm512_add_epi64(a1, sadTail(mask, qt, p1 + c));
        a2 = _mm512_add_epi64(a2, sadTail(mask, qt, p2 + c));
        a3 = _mm512_add_epi64(a3, sadTail(mask, qt, p3 + c));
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
      __m512i a = _mm512_setzero_si512();
      for (int c = 0; c < 64 * full; c += 64) a = _mm512_add_epi64(a, sadChunk(b.query + c, p + c));
      if (tail) a = _mm512_add_epi64(a, sadTail(mask, qt, p + 64 * full));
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
