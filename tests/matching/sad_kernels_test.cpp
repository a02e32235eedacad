// Both SAD kernels against a plain loop of the test's own, on lengths with
// and without a 32-byte tail and offset counts around the AVX2 kernel's
// groups of four; ties to the lowest offset; hand-computed sums.
#include <gtest/gtest.h>

#include <random>
#include <stdexcept>

#include <sys/mman.h>
#include <unistd.h>
#include <string>
#include <vector>

#include "matching/sad_kernels.h"

namespace ratvision::matching {
namespace {

// The kernel's contract written out: for each template, the lowest sum over
// offsets of |query[i] - template[o * offset_bytes + i]|, i < length; ties
// keep the first offset.
void referenceBest(const std::vector<uint8_t>& query, const std::vector<uint8_t>& templates, size_t stride,
                   int num_offsets, int offset_bytes, int length, size_t count, std::vector<uint32_t>& sums,
                   std::vector<int32_t>& offsets) {
  sums.assign(count, 0);
  offsets.assign(count, 0);
  for (size_t e = 0; e < count; ++e) {
    long best = -1;
    for (int o = 0; o < num_offsets; ++o) {
      long s = 0;
      for (int i = 0; i < length; ++i) {
        const int a = query[static_cast<size_t>(i)];
        const int b = templates[e * stride + static_cast<size_t>(o * offset_bytes + i)];
        s += a > b ? a - b : b - a;
      }
      if (best < 0 || s < best) {
        best = s;
        offsets[e] = o;
      }
    }
    sums[e] = static_cast<uint32_t>(best);
  }
}

// Every kernel this CPU runs, by name, as a callable.
struct NamedKernel {
  std::string name;
  SadKernel kernel;
  void operator()(const SadBatch& b, size_t count, uint32_t* sums, int32_t* offsets) const {
    sadBest(kernel, b, count, sums, offsets);
  }
};
std::vector<std::pair<std::string, NamedKernel>> kernels() {
  std::vector<std::pair<std::string, NamedKernel>> k;
  for (SadKernel kernel : supportedSadKernels()) k.push_back({toString(kernel), {toString(kernel), kernel}});
  return k;
}

TEST(SadKernels, PortableIsAlwaysThereAndTheFastestIsSupported) {
  const auto all = supportedSadKernels();
  ASSERT_FALSE(all.empty());
  EXPECT_EQ(all.front(), SadKernel::kPortable);
  EXPECT_EQ(fastestSadKernel(), all.back());
  EXPECT_TRUE(cpuSupports(fastestSadKernel()));
  for (SadKernel k : {SadKernel::kAvx2, SadKernel::kAvx512}) {
    if (cpuSupports(k)) continue;
    const std::vector<uint8_t> bytes(64, 0);
    SadBatch b{bytes.data(), bytes.data(), 0, 1, 0, 1};
    uint32_t s = 0;
    int32_t o = 0;
    EXPECT_THROW(sadBest(k, b, 1, &s, &o), std::logic_error) << toString(k);
  }
}

TEST(SadKernels, BothAgreeWithAPlainLoopOnAnyLength) {
  // Random bytes everywhere, padding included: bytes past a run's end must
  // not count (the AVX2 and AVX-512 tail masks).
  std::mt19937 rng(9);
  for (int length : {1, 7, 31, 32, 33, 63, 64, 65, 100, 127, 128, 129, 500, 600}) {
    for (int offsets : {1, 3, 4, 5, 8, 11, 51}) {
      const int offset_bytes = 10;
      const size_t stride = static_cast<size_t>(length + offsets * offset_bytes);
      const size_t count = 17;
      std::vector<uint8_t> templates(stride * count + 32), query(static_cast<size_t>(length) + 32);
      for (auto& b : templates) b = static_cast<uint8_t>(rng());
      for (auto& b : query) b = static_cast<uint8_t>(rng());
      std::vector<uint32_t> want_sums;
      std::vector<int32_t> want_offsets;
      referenceBest(query, templates, stride, offsets, offset_bytes, length, count, want_sums, want_offsets);
      SadBatch batch{query.data(), templates.data(), stride, offsets, offset_bytes, length};
      for (auto [name, kernel] : kernels()) {
        std::vector<uint32_t> s(count);
        std::vector<int32_t> o(count);
        kernel(batch, count, s.data(), o.data());
        EXPECT_EQ(s, want_sums) << name << " length " << length << " offsets " << offsets;
        EXPECT_EQ(o, want_offsets) << name << " length " << length << " offsets " << offsets;
      }
    }
  }
}

TEST(SadKernels, TiesKeepTheLowestOffset) {
  // A constant template: every offset gives the same sum; the first wins.
  // With 6 offsets the tie spans a group of four and the remainder.
  std::vector<uint8_t> templates(100 + 32, 7), query(40 + 32, 9);
  SadBatch b{query.data(), templates.data(), 100, 6, 10, 40};
  for (auto [name, kernel] : kernels()) {
    uint32_t sum = 0;
    int32_t off = -1;
    kernel(b, 1, &sum, &off);
    EXPECT_EQ(sum, 80u) << name;  // 40 * |9 - 7|
    EXPECT_EQ(off, 0) << name;
  }
}

TEST(SadKernels, TheLastOfTheMostOffsetsCanWin) {
  // kMaxSadOffsets offsets one byte apart over a one-byte run: every byte of
  // the template is 255 but the last, which equals the query, so the last
  // offset (65535, all 16 key bits set) wins with sum 0; with the last byte
  // 255 as well, all tie and offset 0 wins with sum 255 - 3.
  std::vector<uint8_t> query(1 + 64, 3);
  std::vector<uint8_t> tmpl(kMaxSadOffsets + 64, 255);
  tmpl[kMaxSadOffsets - 1] = 3;
  SadBatch b{query.data(), tmpl.data(), 0, kMaxSadOffsets, 1, 1};
  for (auto [name, kernel] : kernels()) {
    uint32_t sum = 1;
    int32_t off = -1;
    kernel(b, 1, &sum, &off);
    EXPECT_EQ(sum, 0u) << name;
    EXPECT_EQ(off, kMaxSadOffsets - 1) << name;
  }
  tmpl[kMaxSadOffsets - 1] = 255;
  for (auto [name, kernel] : kernels()) {
    uint32_t sum = 1;
    int32_t off = -1;
    kernel(b, 1, &sum, &off);
    EXPECT_EQ(sum, 252u) << name;
    EXPECT_EQ(off, 0) << name;
  }
}

TEST(SadKernels, RefuseBatchesWithoutOffsetsOrWithTooMany) {
  const std::vector<uint8_t> bytes(kMaxSadOffsets + 128, 0);
  for (int offsets : {0, kMaxSadOffsets + 1}) {
    SadBatch b{bytes.data(), bytes.data(), 0, offsets, 1, 1};
    uint32_t s = 0;
    int32_t o = 0;
    EXPECT_THROW(sadBest(SadKernel::kPortable, b, 1, &s, &o), std::logic_error) << offsets;
  }
}

TEST(SadKernels, HandComputed) {
  // Query (10 20 30) against the template (0 10 20 30 99) at offsets 0, 1, 2
  // (offset_bytes 1): 10+10+10 = 30, 0, 10+10+69 = 89 -> offset 1, sum 0.
  // A second template (30 20 10 0 0) at stride 5: 20+0+20 = 40, 10+10+30 = 50,
  // 0+20+30 = 50 -> offset 0, sum 40.
  std::vector<uint8_t> query = {10, 20, 30};
  query.resize(3 + 32, 0);
  std::vector<uint8_t> tmpl = {0, 10, 20, 30, 99, 30, 20, 10, 0, 0};
  tmpl.resize(10 + 32, 0);
  SadBatch b{query.data(), tmpl.data(), 5, 3, 1, 3};
  for (auto [name, kernel] : kernels()) {
    uint32_t sum[2];
    int32_t off[2];
    kernel(b, 2, sum, off);
    EXPECT_EQ(sum[0], 0u) << name;
    EXPECT_EQ(off[0], 1) << name;
    EXPECT_EQ(sum[1], 40u) << name;
    EXPECT_EQ(off[1], 0) << name;
  }
}

TEST(SadKernels, AgreeWithAPlainLoopAtAnySpacingAlignmentAndCount) {
  // Offsets 1 to 130 bytes apart (within a 64-byte chunk, a chunk apart and
  // more), blocks starting anywhere in a cache line, and counts that leave
  // 0 to 3 templates after the AVX-512 kernel's groups of four.
  std::mt19937 rng(21);
  const int spacings[] = {1, 7, 10, 63, 64, 65, 130};
  for (int trial = 0; trial < 400; ++trial) {
    const int offset_bytes = spacings[rng() % 7];
    const int offsets = 1 + static_cast<int>(rng() % 14);
    const int length = 1 + static_cast<int>(rng() % 300);
    const size_t span = static_cast<size_t>(offsets - 1) * offset_bytes + length;
    const size_t stride = span + rng() % 70;
    const size_t count = 1 + rng() % 13;
    const size_t shift = rng() % 64;  // where the first block starts
    std::vector<uint8_t> buffer(shift + stride * count + 32), query(static_cast<size_t>(length) + 32);
    const int levels = trial % 4 == 0 ? 3 : 256;  // few levels: many ties
    for (auto& b : buffer) b = static_cast<uint8_t>(rng() % levels);
    for (auto& b : query) b = static_cast<uint8_t>(rng() % levels);
    const std::vector<uint8_t> templates(buffer.begin() + static_cast<long>(shift), buffer.end());
    std::vector<uint32_t> want_sums;
    std::vector<int32_t> want_offsets;
    referenceBest(query, templates, stride, offsets, offset_bytes, length, count, want_sums, want_offsets);
    SadBatch batch{query.data(), buffer.data() + shift, stride, offsets, offset_bytes, length};
    for (auto [name, kernel] : kernels()) {
      std::vector<uint32_t> s(count);
      std::vector<int32_t> o(count);
      kernel(batch, count, s.data(), o.data());
      const std::string where = name + " spacing " + std::to_string(offset_bytes) + " offsets " +
                                std::to_string(offsets) + " length " + std::to_string(length) + " count " +
                                std::to_string(count);
      EXPECT_EQ(s, want_sums) << where;
      EXPECT_EQ(o, want_offsets) << where;
    }
  }
}

TEST(SadKernels, AgreeWithAPlainLoopWhenThePlanIsReadInPasses) {
  // Long runs at many offsets: the AVX-512 plan (about 157 KB and 3.6 MB)
  // is read a few groups at a time over runs of 64 and 8 templates, and
  // each pass keeps the lower of its best and the earlier passes' best.
  struct Case {
    int offsets, offset_bytes, length;
    size_t count;
  };
  std::mt19937 rng(17);
  for (const Case c : {Case{64, 32, 2048, 70}, Case{256, 48, 12288, 13}}) {
    const size_t stride = static_cast<size_t>(c.offsets - 1) * c.offset_bytes + c.length;
    std::vector<uint8_t> templates(stride * c.count + 32), query(static_cast<size_t>(c.length) + 32);
    for (auto& b : templates) b = static_cast<uint8_t>(rng() % 4);  // few levels: close sums, ties
    for (auto& b : query) b = static_cast<uint8_t>(rng() % 4);
    std::vector<uint32_t> want_sums;
    std::vector<int32_t> want_offsets;
    referenceBest(query, templates, stride, c.offsets, c.offset_bytes, c.length, c.count, want_sums, want_offsets);
    const SadBatch batch{query.data(), templates.data(), stride, c.offsets, c.offset_bytes, c.length};
    for (auto [name, kernel] : kernels()) {
      std::vector<uint32_t> s(c.count);
      std::vector<int32_t> o(c.count);
      kernel(batch, c.count, s.data(), o.data());
      EXPECT_EQ(s, want_sums) << name << " offsets " << c.offsets;
      EXPECT_EQ(o, want_offsets) << name << " offsets " << c.offsets;
    }
  }
}

TEST(SadKernels, Avx512PlanSplitsTheStLuciaBlockIntoChunks) {
  // 11 offsets 10 bytes apart over 500 bytes: groups (0-3), (4-7), (8-10 and
  // 10 again). Group 0 reads bytes [0, 530): chunks 0-8, whole for every
  // offset in [30, 500), i.e. chunks 1-6. Group 1: [40, 570), whole in
  // [70, 540): chunks 2-7. Group 2: [80, 600), whole in [100, 580): 2-8.
  const std::vector<uint8_t> query(500 + 32, 1);
  const SadBatch b{query.data(), query.data(), 600, 11, 10, 500};
  const SadChunkPlan plan(b);
  const SadChunkPlanView v = plan.view();
  ASSERT_EQ(v.num_groups, 3u);
  const int want[3][5] = {{0, 0, 9, 1, 7}, {4, 0, 9, 2, 8}, {8, 1, 10, 2, 9}};
  for (int g = 0; g < 3; ++g) {
    EXPECT_EQ(v.groups[g].first_offset, want[g][0]) << g;
    EXPECT_EQ(v.groups[g].first_chunk, want[g][1]) << g;
    EXPECT_EQ(v.groups[g].end_chunk, want[g][2]) << g;
    EXPECT_EQ(v.groups[g].first_whole, want[g][3]) << g;
    EXPECT_EQ(v.groups[g].end_whole, want[g][4]) << g;
  }
  // Group 0, chunk 7 ([448, 512)): offset 0's run ends at 500, so its mask
  // has the low 52 bits; offset 3's run covers the chunk.
  const size_t entry = v.groups[0].first_entry + 4 * 7;
  EXPECT_EQ(v.masks[entry], (uint64_t{1} << 52) - 1);
  EXPECT_EQ(v.masks[entry + 3], ~uint64_t{0});
  // Group 0, chunk 0: offset 1's run starts at byte 10.
  EXPECT_EQ(v.masks[v.groups[0].first_entry + 1], ~uint64_t{0} << 10);
  // The span is 600 bytes: the last chunk holds 24 of them.
  EXPECT_EQ(v.span_masks[9], (uint64_t{1} << 24) - 1);
  EXPECT_EQ(reinterpret_cast<uintptr_t>(v.query_chunks) % 64, 0u);
}

#ifdef __linux__
TEST(SadKernels, PortableAndAvx512ReadNothingOutsideTheRuns) {
  // The last template's span and the query's run end where an unreadable
  // page begins, or the first template and the query start where one ends:
  // a read outside them crashes the test. (The AVX2 kernel reads up to 31
  // bytes past a run, so it is left out.)
  const size_t page = static_cast<size_t>(sysconf(_SC_PAGESIZE));
  const size_t map_bytes = 5 * page;
  void* m = mmap(nullptr, map_bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  ASSERT_NE(m, MAP_FAILED);
  uint8_t* base = static_cast<uint8_t*>(m);
  // Pages: guard, templates, guard, query, guard.
  ASSERT_EQ(mprotect(base, page, PROT_NONE), 0);
  ASSERT_EQ(mprotect(base + 2 * page, page, PROT_NONE), 0);
  ASSERT_EQ(mprotect(base + 4 * page, page, PROT_NONE), 0);
  std::mt19937 rng(5);
  for (uint8_t* p = base + page; p < base + 2 * page; ++p) *p = static_cast<uint8_t>(rng());
  for (uint8_t* p = base + 3 * page; p < base + 4 * page; ++p) *p = static_cast<uint8_t>(rng());
  struct Case {
    int offsets, offset_bytes, length;
  };
  for (const Case c : {Case{11, 10, 156}, Case{11, 10, 200}, Case{5, 64, 100}, Case{3, 1, 61}}) {
    for (const bool at_end : {false, true}) {  // against the page after the runs, or the page before
      const size_t span = static_cast<size_t>(c.offsets - 1) * c.offset_bytes + c.length;
      const size_t count = page / span;
      const uint8_t* templates = at_end ? base + 2 * page - count * span : base + page;
      const uint8_t* query = at_end ? base + 4 * page - c.length : base + 3 * page;
      const std::vector<uint8_t> q(query, query + c.length);
      const std::vector<uint8_t> t(templates, templates + count * span);
      std::vector<uint32_t> want_sums;
      std::vector<int32_t> want_offsets;
      referenceBest(q, t, span, c.offsets, c.offset_bytes, c.length, count, want_sums, want_offsets);
      const SadBatch b{query, templates, span, c.offsets, c.offset_bytes, c.length};
      for (SadKernel k : {SadKernel::kPortable, SadKernel::kAvx512}) {
        if (!cpuSupports(k)) continue;
        std::vector<uint32_t> s(count);
        std::vector<int32_t> o(count);
        sadBest(k, b, count, s.data(), o.data());
        EXPECT_EQ(s, want_sums) << toString(k) << " length " << c.length << " at end " << at_end;
        EXPECT_EQ(o, want_offsets) << toString(k) << " length " << c.length << " at end " << at_end;
      }
    }
  }
  munmap(m, map_bytes);
}
#endif

}  // namespace
}  // namespace ratvision::matching
