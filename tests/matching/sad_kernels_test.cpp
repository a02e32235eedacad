#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "matching/sad_kernels.h"

namespace ratvision::matching {
namespace {

TEST(SadKernels, Avx2AgreesWithScalarOnAnyLength) {
  if (!cpuHasAvx2()) GTEST_SKIP() << "this CPU has no AVX2";
  std::mt19937 rng(9);
  for (int length : {1, 7, 31, 32, 33, 64, 100, 500, 600}) {
    for (int offsets : {1, 3, 4, 5, 11}) {
      const int offset_bytes = 10;
      const size_t stride = static_cast<size_t>(length + offsets * offset_bytes);
      const size_t count = 17;
      std::vector<uint8_t> templates(stride * count + 32), query(length + 32);
      for (auto& b : templates) b = static_cast<uint8_t>(rng());
      for (auto& b : query) b = static_cast<uint8_t>(rng());
      SadBatch batch{query.data(), templates.data(), stride, offsets, offset_bytes, length};
      std::vector<uint32_t> s1(count), s2(count);
      std::vector<int32_t> o1(count), o2(count);
      sadBestScalar(batch, count, s1.data(), o1.data());
      sadBestAvx2(batch, count, s2.data(), o2.data());
      EXPECT_EQ(s1, s2) << "length " << length << " offsets " << offsets;
      EXPECT_EQ(o1, o2);
    }
  }
}

TEST(SadKernels, ScalarHandComputed) {
  const uint8_t query[] = {10, 20, 30};
  const uint8_t tmpl[] = {0, 10, 20, 30, 99};
  SadBatch b{query, tmpl, 5, 3, 1, 3};
  uint32_t sum;
  int32_t off;
  sadBestScalar(b, 1, &sum, &off);
  EXPECT_EQ(sum, 0u);
  EXPECT_EQ(off, 1);
}

}  // namespace
}  // namespace ratvision::matching
