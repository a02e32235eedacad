// The CSV rules shared by match lists, revisit lists and positions.

#include <gtest/gtest.h>

#include <string>

#include "common/error.h"
#include "datasets/ground_truth.h"
#include "tests/datasets/input_error.h"
#include "tests/support/temp_dir.h"

namespace ratvision::datasets {
namespace {
namespace fs = std::filesystem;
using ratvision::testing::has;
using ratvision::testing::inputError;

fs::path writeFile(const std::string& name, const std::string& text) {
  return ratvision::testing::writeFile("csv_" + name, text);
}

const std::string kBom = "\xEF\xBB\xBF";

TEST(Csv, ByteOrderMarkIsSkippedWithAndWithoutHeader) {
  // Without the skip, "\xEF\xBB\xBF0" is not a number: the first row would be
  // taken for a header and dropped.
  GroundTruth gt = loadMatchList(writeFile("bom.csv", kBom + "0,1\n2,0\n"), 3, 3);
  EXPECT_EQ(gt.numPairs(), 2u);
  EXPECT_TRUE(gt.contains(0, 1));
  gt = loadMatchList(writeFile("bom_header.csv", kBom + "query,ref\n0,1\n"), 3, 3);
  EXPECT_EQ(gt.numPairs(), 1u);
  EXPECT_TRUE(gt.contains(0, 1));
  auto poses = loadPositions(writeFile("bom_pos.csv", kBom + "0,1.5,2\n1,3,4\n"), 2);
  EXPECT_DOUBLE_EQ(poses[0].x, 1.5);
  // Only at the start of the file.
  EXPECT_TRUE(has(inputError([&] { loadMatchList(writeFile("bom_mid.csv", "0,1\n" + kBom + "2,0\n"), 3, 3); }),
                  "bom_mid.csv:2: column 1"));
}

TEST(Csv, ExtraColumnsNameFileAndLine) {
  EXPECT_TRUE(has(inputError([&] { loadMatchList(writeFile("wide.csv", "query,ref,hard\n0,1,1\n1,1,0,7\n"), 3, 3); }),
                  "wide.csv:3: expected at most 3 columns (query,ref[,hard]), got 4"));
  EXPECT_TRUE(has(inputError([&] { loadPositions(writeFile("wide_pos.csv", "0,0,0,0\n1,1,1,0,9\n"), 2); }),
                  "wide_pos.csv:2: expected at most 4 columns (frame,x,y[,theta]), got 5"));
  EXPECT_TRUE(has(inputError([&] { loadMatchList(writeFile("comma.csv", "0,1,\n"), 3, 3); }),
                  "comma.csv:1: hard flag (1: hard pair, 0: soft pair) '' must be 1 or 0"));
}

TEST(Csv, FrameGivenTwiceNamesBothLines) {
  auto p = writeFile("dup.csv", "frame,x,y\n0,0,0\n1,1,1\n\n0,2,2\n");
  EXPECT_TRUE(has(inputError([&] { loadPositions(p, 2); }), "dup.csv:5: frame 0 is given twice (lines 2 and 5)"));
}

TEST(Csv, ThetaOnSomeRowsOnlyNamesTheFirstRowThatDiffers) {
  auto p = writeFile("some_theta.csv", "frame,x,y,theta\n0,0,0,0.1\n1,1,1,0.2\n2,2,2\n3,3,3\n");
  EXPECT_TRUE(has(inputError([&] { loadPositions(p, 4); }), "some_theta.csv:4: has no theta, but line 2 does"));
  p = writeFile("late_theta.csv", "0,0,0\n1,1,1\n2,2,2,0.5\n");
  EXPECT_TRUE(has(inputError([&] { loadPositions(p, 3); }), "late_theta.csv:3: gives theta, but line 1 does not"));
  bool theta = true;
  loadPositions(writeFile("no_theta.csv", "0,0,0\n1,1,1\n"), 2, &theta);
  EXPECT_FALSE(theta);
  loadPositions(writeFile("all_theta.csv", "0,0,0,1\n1,1,1,2\n"), 2, &theta);
  EXPECT_TRUE(theta);
}

TEST(Csv, HugeFieldsAreCutInMessages) {
  std::string m = inputError([&] { loadMatchList(writeFile("long.csv", "0," + std::string(200, '7') + "\n"), 3, 3); });
  EXPECT_TRUE(has(m, "long.csv:1: ref index " + std::string(80, '7') + "... (200 bytes) is beyond the sequence (3 frames)"));
  EXPECT_LT(m.size(), 300u);
  const std::string huge(100000, '7');  // beyond double: not a number
  m = inputError([&] { loadMatchList(writeFile("huge.csv", "0," + huge + "\n"), 3, 3); });
  EXPECT_TRUE(has(m, "huge.csv:1: column 2 '" + std::string(80, '7') + "... (100000 bytes)' is not a number"));
  EXPECT_LT(m.size(), 300u);
  m = inputError([&] { loadMatchList(writeFile("junk.csv", "0,1\n1,x" + huge + "\n"), 3, 3); });
  EXPECT_TRUE(has(m, "junk.csv:2: column 2 'x" + std::string(79, '7') + "... (100001 bytes)' is not a number"));
  EXPECT_LT(m.size(), 300u);
  m = inputError([&] { loadPositions(writeFile("ctrl.csv", "0,1\x1b[2J,0\n"), 1); });
  EXPECT_TRUE(has(m, "column 2 '1?[2J' is not a number"));  // control characters shown as '?'
  m = inputError([&] { loadPositions(writeFile("big.csv", "1e300,0,0\n"), 1); });
  EXPECT_TRUE(has(m, "big.csv:1: frame index 1e300 is beyond the sequence (1 frames)"));
}

TEST(Csv, IndicesAreWholeNumbersBelowTheFrameCount) {
  // 3 frames: index 2 is the last one, 3 is beyond; 1.0 is a whole number,
  // 1.5 is not and is refused rather than truncated to 1.
  GroundTruth gt = loadMatchList(writeFile("idx_ok.csv", "2,2\n1.0,0\n"), 3, 3);
  EXPECT_TRUE(gt.contains(2, 2));
  EXPECT_TRUE(gt.contains(1, 0));
  EXPECT_TRUE(has(inputError([&] { loadMatchList(writeFile("idx_end.csv", "3,0\n"), 3, 3); }),
                  "idx_end.csv:1: query index 3 is beyond the sequence (3 frames)"));
  EXPECT_TRUE(has(inputError([&] { loadMatchList(writeFile("idx_ref_end.csv", "0,3\n"), 3, 3); }),
                  "idx_ref_end.csv:1: ref index 3 is beyond the sequence (3 frames)"));
  EXPECT_TRUE(has(inputError([&] { loadMatchList(writeFile("idx_frac.csv", "0,0\n1.5,0\n"), 3, 3); }),
                  "idx_frac.csv:2: query index '1.5' must be a non-negative integer"));
}

TEST(Csv, OnlyTheFirstRowCanBeAHeader) {
  // A later non-numeric row is an error naming its line, not a second header.
  EXPECT_TRUE(has(inputError([&] { loadMatchList(writeFile("late_header.csv", "query,ref\n0,1\nquery,ref\n"), 3, 3); }),
                  "late_header.csv:3: column 1 'query' is not a number"));
}

TEST(Csv, PairListedTwiceCountsOnce) {
  GroundTruth gt = loadMatchList(writeFile("twice.csv", "0,1\n0,1\n0,2\n"), 3, 3);
  EXPECT_EQ(gt.numPairs(), 2u);
  EXPECT_EQ(gt.refsOf(0).size(), 2u);
}

}  // namespace
}  // namespace ratvision::datasets
