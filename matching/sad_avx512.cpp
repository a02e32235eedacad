// Compiled with -mavx512f -mavx512bw; called only after cpuSupports(kAvx512).
// Like the AVX2 kernel it uses no inline code from headers other than the
// intrinsics. The tail of a run is read with a masked load, so nothing past
// the run is touched.
//
// Offsets go in groups of four that share each query load. A group's four
// sums are reduced together in vector registers and turned into keys
// (sum << 16 | offset), so the lowest key is the lowest sum with ties to the
// lowest offset, and one vector minimum per group replaces a horizontal sum
// and a scalar comparison per offset. The last group repeats the last
// offset where fewer than four are left; a repeated offset gives the same
// key, so it changes nothing.
#include <immintrin.h>

#include "matching/sad_kernels.h"

namespace ratvision::matching {
namespace {

// GCC 12 warns (-Wmaybe-uninitialized, falsely) on the unmasked forms of
// these intrinsics, which start from an undefined vector; the zero-masked
// forms with every lane selected are the same instructions without it.
constexpr __mmask8 kAll = 0xff;
inline __m512i add(__m512i a, __m512i b) { return _mm512_maskz_add_epi64(kAll, a, b); }
inline __m512i minU64(__m512i a, __m512i b) { return _mm512_maskz_min_epu64(kAll, a, b); }
template <int kImm>
inline __m512i shuffleBlocks(__m512i a, __m512i b) { return _mm512_maskz_shuffle_i64x2(kAll, a, b, kImm); }

// The totals of the eight 64-bit lanes of a0, a1, a2, a3, each twice: lanes
// (0, 2) hold a0's, (1, 3) a1's, (4, 6) a2's and (5, 7) a3's.
inline __m512i groupTotals(__m512i a0, __m512i a1, __m512i a2, __m512i a3) {
  const __m512i s01 = add(_mm512_maskz_unpacklo_epi64(kAll, a0, a1), _mm512_maskz_unpackhi_epi64(kAll, a0, a1));
  const __m512i s23 = add(_mm512_maskz_unpacklo_epi64(kAll, a2, a3), _mm512_maskz_unpackhi_epi64(kAll, a2, a3));
  const __m512i z = add(shuffleBlocks<_MM_SHUFFLE(2, 0, 2, 0)>(s01, s23), shuffleBlocks<_MM_SHUFFLE(3, 1, 3, 1)>(s01, s23));
  return add(z, shuffleBlocks<_MM_SHUFFLE(2, 3, 0, 1)>(z, z));
}

// The offset of each lane of groupTotals within its group.
inline __m512i groupLaneOffsets() { return _mm512_setr_epi64(0, 1, 0, 1, 2, 3, 2, 3); }

// The lowest of the eight unsigned 64-bit lanes.
inline uint64_t laneMin(__m512i v) {
  v = minU64(v, shuffleBlocks<_MM_SHUFFLE(1, 0, 3, 2)>(v, v));
  v = minU64(v, shuffleBlocks<_MM_SHUFFLE(2, 3, 0, 1)>(v, v));
  v = minU64(v, _mm512_maskz_shuffle_epi32(0xffff, v, _MM_PERM_BADC));
  return static_cast<uint64_t>(_mm_cvtsi128_si64(_mm512_maskz_extracti32x4_epi32(0xf, v, 0)));
}

}  // namespace

void sadBestAvx512(const SadBatch& b, size_t count, uint32_t* best_sum, int32_t* best_offset) {
  const int full = b.length / 64;
  const int tail = b.length % 64;
  const __mmask64 mask = tail ? (~0ULL >> (64 - tail)) : 0;
  const __m512i q_tail = _mm512_maskz_loadu_epi8(mask, b.query + 64 * full);
  const int last_o = b.num_offsets - 1;
  const __m512i last = _mm512_set1_epi64(last_o);
  const __m512i lane_offsets = groupLaneOffsets();
  const auto at = [&](const uint8_t* t, int o) { return t + static_cast<size_t>(o < last_o ? o : last_o) * b.offset_bytes; };
  for (size_t e = 0; e < count; ++e) {
    const uint8_t* t = b.templates + e * b.stride;
    __m512i best = _mm512_set1_epi64(-1);
    for (int o = 0; o < b.num_offsets; o += 4) {
      const uint8_t* p0 = at(t, o);
      const uint8_t* p1 = at(t, o + 1);
      const uint8_t* p2 = at(t, o + 2);
      const uint8_t* p3 = at(t, o + 3);
      __m512i a0 = _mm512_setzero_si512(), a1 = a0, a2 = a0, a3 = a0;
      for (int c = 0; c < 64 * full; c += 64) {
        const __m512i q = _mm512_loadu_si512(b.query + c);
        a0 = add(a0, _mm512_sad_epu8(q, _mm512_loadu_si512(p0 + c)));
        a1 = add(a1, _mm512_sad_epu8(q, _mm512_loadu_si512(p1 + c)));
        a2 = add(a2, _mm512_sad_epu8(q, _mm512_loadu_si512(p2 + c)));
        a3 = add(a3, _mm512_sad_epu8(q, _mm512_loadu_si512(p3 + c)));
      }
      if (tail) {
        const int c = 64 * full;
        a0 = add(a0, _mm512_sad_epu8(q_tail, _mm512_maskz_loadu_epi8(mask, p0 + c)));
        a1 = add(a1, _mm512_sad_epu8(q_tail, _mm512_maskz_loadu_epi8(mask, p1 + c)));
        a2 = add(a2, _mm512_sad_epu8(q_tail, _mm512_maskz_loadu_epi8(mask, p2 + c)));
        a3 = add(a3, _mm512_sad_epu8(q_tail, _mm512_maskz_loadu_epi8(mask, p3 + c)));
      }
      const __m512i offset = minU64(add(_mm512_set1_epi64(o), lane_offsets), last);
      const __m512i keys = _mm512_or_si512(_mm512_maskz_slli_epi64(kAll, groupTotals(a0, a1, a2, a3), kOffsetKeyBits), offset);
      best = minU64(best, keys);
    }
    const uint64_t key = laneMin(best);
    best_sum[e] = static_cast<uint32_t>(key >> kOffsetKeyBits);
    best_offset[e] = static_cast<int32_t>(key & ((uint64_t{1} << kOffsetKeyBits) - 1));
  }
}

}  // namespace ratvision::matching
