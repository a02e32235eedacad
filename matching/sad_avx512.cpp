// Compiled with -mavx512f -mavx512bw; called only after cpuSupports(kAvx512).
// Like the AVX2 kernel it uses no inline code from headers other than the
// intrinsics (the plan comes in as plain pointers).
//
// The kernel follows a SadChunkPlan: each 64-byte chunk of a template block
// is loaded once per group of four offsets and compared with the query as
// each of the four offsets sees it, so every load is shared by four SADs
// (loading a template at each offset instead, nearly every load crosses a
// cache line, and those cost twice). Where a run covers only part of a
// chunk, the chunk's other bytes are zeroed (the plan's query is zero there
// too), so they add nothing. Chunks past the span are read with a masked
// load, so nothing outside the span is touched.
//
// Four templates go through together, so that each query chunk loaded also
// serves four templates, and the four after the next four are prefetched
// meanwhile. A group's four sums are reduced in vector registers to keys
// (sum << 16 | offset): the lowest key is the lowest sum with ties to the
// lowest offset, and a repeated last offset gives the same key, so it
// changes nothing.
//
// A plan too large for the L2 cache (many offsets of long runs) is read in
// passes of a few groups each, over a run of templates that stays in the
// cache between passes; each pass keeps the lower of its keys and the
// earlier passes'.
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

constexpr int kTile = 4;  // templates compared together

// Templates t, t + stride, ... (N of them) over the offsets of groups
// [g0, g1) into best_sum[0, N), best_offset[0, N); with `merge`, the best of
// these and of what the arrays already hold (earlier groups).
template <int N>
void scanTile(const SadBatch& b, const SadChunkPlanView& plan, size_t g0, size_t g1, bool merge, const uint8_t* t,
              uint32_t* best_sum, int32_t* best_offset) {
  const __m512i last = _mm512_set1_epi64(b.num_offsets - 1);
  const __m512i lane_offsets = groupLaneOffsets();
  const __m512i* query_chunks = reinterpret_cast<const __m512i*>(plan.query_chunks);
  __m512i best[N];
#pragma GCC unroll 4
  for (int n = 0; n < N; ++n) best[n] = _mm512_set1_epi64(-1);
  for (size_t gi = g0; gi < g1; ++gi) {
    const SadChunkGroup& g = plan.groups[gi];
    // Indexed by 4 * (chunk - first chunk) + offset within the group.
    const __m512i* q = query_chunks + g.first_entry;
    const uint64_t* m = plan.masks + g.first_entry;
    __m512i a[N][4];
#pragma GCC unroll 4
    for (int n = 0; n < N; ++n)
#pragma GCC unroll 4
      for (int j = 0; j < 4; ++j) a[n][j] = _mm512_setzero_si512();
    const auto masked = [&](int k) {
      const size_t at = 64 * static_cast<size_t>(k);
      const size_t e = 4 * static_cast<size_t>(k - g.first_chunk);
      __m512i v[N];
#pragma GCC unroll 4
      for (int n = 0; n < N; ++n) v[n] = _mm512_maskz_loadu_epi8(plan.span_masks[k], t + n * b.stride + at);
#pragma GCC unroll 4
      for (int j = 0; j < 4; ++j) {
        const __m512i qj = _mm512_load_si512(q + e + j);
        const __mmask64 mj = m[e + j];
#pragma GCC unroll 4
        for (int n = 0; n < N; ++n) a[n][j] = add(a[n][j], _mm512_sad_epu8(qj, _mm512_maskz_mov_epi8(mj, v[n])));
      }
    };
    for (int k = g.first_chunk; k < g.first_whole; ++k) masked(k);
    for (int k = g.first_whole; k < g.end_whole; ++k) {
      const size_t at = 64 * static_cast<size_t>(k);
      const size_t e = 4 * static_cast<size_t>(k - g.first_chunk);
      __m512i v[N];
#pragma GCC unroll 4
      for (int n = 0; n < N; ++n) v[n] = _mm512_loadu_si512(t + n * b.stride + at);
#pragma GCC unroll 4
      for (int j = 0; j < 4; ++j) {
        const __m512i qj = _mm512_load_si512(q + e + j);
#pragma GCC unroll 4
        for (int n = 0; n < N; ++n) a[n][j] = add(a[n][j], _mm512_sad_epu8(qj, v[n]));
      }
    }
    for (int k = g.end_whole; k < g.end_chunk; ++k) masked(k);
    const __m512i offset = minU64(add(_mm512_set1_epi64(g.first_offset), lane_offsets), last);
#pragma GCC unroll 4
    for (int n = 0; n < N; ++n) {
      const __m512i sums = groupTotals(a[n][0], a[n][1], a[n][2], a[n][3]);
      best[n] = minU64(best[n], _mm512_or_si512(_mm512_maskz_slli_epi64(kAll, sums, kOffsetKeyBits), offset));
    }
  }
#pragma GCC unroll 4
  for (int n = 0; n < N; ++n) {
    uint64_t key = laneMin(best[n]);
    if (merge) {
      const uint64_t before = (uint64_t{best_sum[n]} << kOffsetKeyBits) | static_cast<uint64_t>(best_offset[n]);
      if (before < key) key = before;
    }
    best_sum[n] = static_cast<uint32_t>(key >> kOffsetKeyBits);
    best_offset[n] = static_cast<int32_t>(key & ((uint64_t{1} << kOffsetKeyBits) - 1));
  }
}

// Templates [0, count) over groups [g0, g1), in tiles of four; the first
// pass over them (g0 = 0) prefetches, later passes find them in the cache.
void scanTemplates(const SadBatch& b, const SadChunkPlanView& plan, size_t g0, size_t g1, size_t count,
                   const uint8_t* templates, uint32_t* best_sum, int32_t* best_offset) {
  // The bytes each template's runs read.
  const size_t span = static_cast<size_t>(b.num_offsets - 1) * b.offset_bytes + static_cast<size_t>(b.length);
  const bool merge = g0 > 0;
  size_t e = 0;
  for (; e + kTile <= count; e += kTile) {
    if (!merge && e + 3 * kTile <= count) {  // the tile after next, while this one is compared
      for (int n = 0; n < kTile; ++n) {
        const char* next = reinterpret_cast<const char*>(templates + (e + 2 * kTile + n) * b.stride);
        for (size_t i = 0; i < span; i += 64) _mm_prefetch(next + i, _MM_HINT_T0);
        _mm_prefetch(next + span - 1, _MM_HINT_T0);  // the last line, when the block starts mid-line
      }
    }
    scanTile<kTile>(b, plan, g0, g1, merge, templates + e * b.stride, best_sum + e, best_offset + e);
  }
  for (; e < count; ++e) scanTile<1>(b, plan, g0, g1, merge, templates + e * b.stride, best_sum + e, best_offset + e);
}

// A pass reads at most this much of the plan (query chunks and masks), so
// that it stays in the L2 cache; when the plan needs several passes, each
// pass covers at most kPassBlockBytes of templates, which stay there too
// for the next pass.
constexpr size_t kPassPlanBytes = 128 * 1024;
constexpr size_t kPassBlockBytes = 256 * 1024;

size_t planBytes(const SadChunkGroup& g) { return 4 * static_cast<size_t>(g.end_chunk - g.first_chunk) * (64 + 8); }

}  // namespace

void sadBestAvx512(const SadBatch& b, const SadChunkPlanView& plan, size_t count, uint32_t* best_sum,
                   int32_t* best_offset) {
  // The end of the pass that starts at group g0: groups while they fit, at least one.
  const auto passEnd = [&](size_t g0) {
    size_t g1 = g0 + 1, bytes = planBytes(plan.groups[g0]);
    while (g1 < plan.num_groups && bytes + planBytes(plan.groups[g1]) <= kPassPlanBytes) bytes += planBytes(plan.groups[g1++]);
    return g1;
  };
  const bool one_pass = passEnd(0) == plan.num_groups;
  size_t per_run = count;  // templates taken through every pass before the next ones
  if (!one_pass) {
    per_run = kPassBlockBytes / (b.stride ? b.stride : 1) / kTile * kTile;
    if (per_run < kTile) per_run = kTile;
  }
  for (size_t first = 0; first < count; first += per_run) {
    const size_t n = count - first < per_run ? count - first : per_run;
    for (size_t g0 = 0; g0 < plan.num_groups;) {
      const size_t g1 = passEnd(g0);
      scanTemplates(b, plan, g0, g1, n, b.templates + first * b.stride, best_sum + first, best_offset + first);
      g0 = g1;
    }
  }
}

}  // namespace ratvision::matching
