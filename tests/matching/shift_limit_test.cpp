// The largest shift OpenRatSLAM allows, 2s < X, compares every row: its row
// loop runs from `shift` to TEMPLATE_SIZE - shift, so the last row starts at
// (Y - 1) X + s, below Y X - s whenever 2s < X. At X = 10, s = 4 (3s >= X,
// which the old cap refused) two templates differing only in the last row
// must give a nonzero error, on both store paths.
#include <gtest/gtest.h>

#include "matching/template_store.h"

namespace ratvision::matching {
namespace {
using descriptors::DenseDescriptor;
using descriptors::ShiftedSad;

TEST(ShiftLimit, LargestShiftComparesTheLastRow) {
  constexpr int kRows = 3, kCols = 10, kShift = 4;
  // Rows 0 and 1 are the ramp j/16 in both; row 2 is the ramp in the stored
  // template and the ramp + 1/64 in the query. value_max 255/256 makes the
  // fast path's step 1/256, so every cell here is stored without loss.
  DenseDescriptor stored{kRows, kCols, {}}, query{kRows, kCols, {}};
  for (int y = 0; y < kRows; ++y)
    for (int x = 0; x < kCols; ++x) {
      stored.values.push_back(x / 16.0);
      query.values.push_back(x / 16.0 + (y == kRows - 1 ? 1 / 64.0 : 0.0));
    }
  ShiftedSad c;
  c.shift = kShift;
  c.value_max = 255.0 / 256.0;
  for (StorePath path : {StorePath::kExact, StorePath::kFast}) {
    SCOPED_TRACE(toString(path));
    TemplateStore store(kRows, kCols, c, path);
    store.add(stored);
    EXPECT_EQ(store.comparedCells(), kRows * (kCols - 2 * kShift));  // 3 rows x 2 columns
    const Match m = store.compare(store.prepare(query), 0);
    // Offset 4 (shift 0): rows 0 and 1 agree, row 2 differs by 1/64 in both
    // compared columns: 2/64 over 6 cells. Any other offset o adds at least
    // 2 * |o - 4| / 16 in each of rows 0 and 1, 0.25 / 6 or more.
    EXPECT_EQ(m.shift, 0);
    EXPECT_NEAR(m.error, (2 / 64.0) / 6, 1e-12);  // 0.0052083; 0 if the last row were dropped
  }
}

}  // namespace
}  // namespace ratvision::matching
