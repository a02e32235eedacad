// Both SAD kernels against a plain loop of the test's own, on lengths with
// and without a 32-byte tail and offset counts around the AVX2 kernel's
// groups of four; ties to the lowest offset; hand-computed sums.
#include <gtest/gtest.h>

#include <random>
#include <stdexcept>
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

}  // namespace
}  // namespace ratvision::matching
