#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <numbers>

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
  return ratvision::testing::writeFile("gt_" + name, text);
}

TEST(MatchList, ReadsPairsWithHeaderAndHardColumn) {
  auto p = writeFile("ok.csv", "query,ref,hard\n0,0,1\n0,1,0\n\n2,1,1\n");
  GroundTruth gt = loadMatchList(p, 3, 2);
  EXPECT_EQ(gt.numPairs(), 3u);
  EXPECT_TRUE(gt.contains(0, 1));
  EXPECT_TRUE(gt.contains(2, 1));
  EXPECT_FALSE(gt.contains(1, 0));
  EXPECT_TRUE(gt.hasRefBefore(2, 2));
  EXPECT_FALSE(gt.hasRefBefore(2, 1));
}

TEST(MatchList, TheHardColumnMarksSoftPairs) {
  auto p = writeFile("soft.csv", "query,ref,hard\n0,0,1\n0,1,0\n1,0,0\n1,1,1\n1,1,0\n");
  GroundTruth gt = loadMatchList(p, 2, 2);
  EXPECT_EQ(gt.numPairs(), 4u);
  EXPECT_EQ(gt.numHardPairs(), 2u);  // (1,1) given hard and soft is hard
  EXPECT_TRUE(gt.isHard(0, 0));
  EXPECT_TRUE(gt.isSoftOnly(0, 1));
  EXPECT_TRUE(gt.isHard(1, 1));
  EXPECT_FALSE(gt.isSoftOnly(1, 1));
  EXPECT_TRUE(gt.isSoftOnly(1, 0));
  EXPECT_TRUE(gt.hasSoftPairs());
  // Only hard pairs make a query reachable for recall.
  EXPECT_FALSE(gt.hasRefBefore(1, 1));
  EXPECT_TRUE(gt.hasRefBefore(1, 2));
  EXPECT_EQ(gt.hardRefsOf(0), std::vector<uint32_t>{0});
  // Without the column every pair is hard.
  GroundTruth all = loadMatchList(writeFile("nohard.csv", "0,1\n1,0\n"), 2, 2);
  EXPECT_EQ(all.numHardPairs(), 2u);
  EXPECT_FALSE(all.hasSoftPairs());
  // Renumbering keeps each pair's kind.
  GroundTruth one = gt.asOneSequence();
  EXPECT_TRUE(one.isSoftOnly(2, 1));
  EXPECT_TRUE(one.isSoftOnly(3, 0));
  EXPECT_TRUE(one.isHard(3, 1));
  GroundTruth part = gt.restricted(0, 1, 1, 2);
  EXPECT_TRUE(part.isSoftOnly(0, 0));
}

TEST(MatchList, AHardFlagOtherThanZeroOrOneAndAllSoftAreInputErrors) {
  auto p = writeFile("two.csv", "query,ref,hard\n0,0,2\n");
  EXPECT_TRUE(has(inputError([&] { loadMatchList(p, 2, 2); }),
                  "two.csv:2: hard flag (1: hard pair, 0: soft pair) '2' must be 1 or 0"));
  for (const std::string flag : {"1.0", "1e0", "-0", "0.5", "yes", "01"}) {
    p = writeFile("flag.csv", "query,ref,hard\n0,0,1\n1,1," + flag + "\n");
    EXPECT_TRUE(has(inputError([&] { loadMatchList(p, 2, 2); }), "flag.csv:3: hard flag (1: hard pair, 0: soft pair) '" + flag + "' must be 1 or 0")) << flag;
  }
  p = writeFile("allsoft.csv", "0,0,0\n1,1,0\n");
  EXPECT_TRUE(has(inputError([&] { loadMatchList(p, 2, 2); }), "allsoft.csv: every pair is soft"));
  p = writeFile("allsoft_seq.csv", "9,1,0\n");
  EXPECT_TRUE(has(inputError([&] { loadRevisitList(p, 10, 2); }), "allsoft_seq.csv: no hard ground-truth pair"));
}

TEST(MatchList, BadRowsNameFileAndLine) {
  auto p = writeFile("nan.csv", "query,ref\n0,0\n1,x\n");
  EXPECT_NE(inputError([&] { loadMatchList(p, 3, 3); }).find("nan.csv:3: column 2 'x' is not a number"),
            std::string::npos);
  p = writeFile("neg.csv", "0,0\n-1,0\n");
  EXPECT_NE(inputError([&] { loadMatchList(p, 3, 3); }).find("neg.csv:2: query index '-1' must be a non-negative"),
            std::string::npos);
  p = writeFile("far.csv", "0,0\n1,7\n");
  EXPECT_NE(inputError([&] { loadMatchList(p, 3, 3); }).find("far.csv:2: ref index 7 is beyond the sequence (3 frames)"),
            std::string::npos);
  p = writeFile("short.csv", "0\n");
  EXPECT_NE(inputError([&] { loadMatchList(p, 3, 3); }).find("short.csv:1"), std::string::npos);
  EXPECT_NE(inputError([&] { loadMatchList("/nonexistent/gt.csv", 3, 3); }).find("/nonexistent/gt.csv"),
            std::string::npos);
}

TEST(MatchList, AsOneSequenceShiftsQueriesPastTheRefs) {
  GroundTruth gt(2, 3);
  gt.add(0, 2);
  gt.add(1, 0);
  GroundTruth one = gt.asOneSequence();
  EXPECT_EQ(one.numQueries(), 5u);
  EXPECT_TRUE(one.contains(3, 2));
  EXPECT_TRUE(one.contains(4, 0));
  EXPECT_EQ(one.numPairs(), 2u);
}

TEST(MatchList, RestrictedKeepsThePairsInsideAndRenumbersThem) {
  GroundTruth gt(6, 6);
  gt.add(2, 2);  // inside: (0, 0) of the range 2..4
  gt.add(4, 3);  // inside: (2, 1)
  gt.add(5, 3);  // query past the range
  gt.add(3, 1);  // ref before it
  gt.add(1, 4);  // query before it
  gt.add(3, 5);  // ref one past its end
  const GroundTruth r = gt.restricted(2, 5, 2, 5);
  EXPECT_EQ(r.numQueries(), 3u);
  EXPECT_EQ(r.numRefs(), 3u);
  EXPECT_EQ(r.numPairs(), 2u);
  EXPECT_TRUE(r.contains(0, 0));
  EXPECT_TRUE(r.contains(2, 1));
}

TEST(Positions, RevisitsNeedRadiusGapAndHeading) {
  // Frames 0..5 along x, then frame 6 back at frame 1's place facing the same
  // way, frame 7 at frame 2's place facing backwards.
  std::vector<Pose2> poses = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0},
                              {4, 0, 0}, {5, 0, 0}, {1.2, 0.1, 0.1}, {2, 0, std::numbers::pi}};
  GroundTruth gt = revisitsFromPoses(poses, 0.5, 2, 0.5);
  EXPECT_TRUE(gt.contains(6, 1));
  EXPECT_EQ(gt.refsOf(6).size(), 1u);
  EXPECT_TRUE(gt.refsOf(7).empty());  // wrong heading
  GroundTruth no_heading = revisitsFromPoses(poses, 0.5, 2, -1);
  EXPECT_TRUE(no_heading.contains(7, 2));
  GroundTruth big_gap = revisitsFromPoses(poses, 0.5, 5, -1);
  EXPECT_FALSE(big_gap.contains(6, 1));  // 6 - 1 = 5 is not more than the gap
  EXPECT_TRUE(big_gap.contains(7, 1) == false);
}

TEST(Positions, ReadsCsvAndRequiresEveryFrame) {
  auto p = writeFile("pos.csv", "frame,x,y,theta\n0,0,0,0\n1,1.5,2,0.5\n");
  bool theta = false;
  auto poses = loadPositions(p, 2, &theta);
  EXPECT_TRUE(theta);
  EXPECT_DOUBLE_EQ(poses[1].x, 1.5);
  EXPECT_DOUBLE_EQ(poses[1].theta, 0.5);
  EXPECT_NE(inputError([&] { loadPositions(p, 3); }).find("no position for frame 2"), std::string::npos);
  auto q = writeFile("pos_xy.csv", "0,0,0\n1,1,1\n");
  loadPositions(q, 2, &theta);
  EXPECT_FALSE(theta);
}

TEST(RevisitList, LeavesOutAndCountsRowsWithinTheGap) {
  // Gap 2: frame t is compared with r < t - 2, i.e. r + 2 < t.
  auto p = writeFile("revisit.csv", "query,ref,hard\n5,1,1\n5,3,1\n4,2,0\n9,0,1\n9,6,1\n");
  size_t ignored = 99;
  GroundTruth gt = loadRevisitList(p, 10, 2, &ignored);
  EXPECT_EQ(ignored, 2u);  // (5,3) and (4,2): r + 2 == t
  EXPECT_EQ(gt.numPairs(), 3u);
  EXPECT_TRUE(gt.contains(5, 1));
  EXPECT_TRUE(gt.contains(9, 6));
  EXPECT_FALSE(gt.contains(5, 3));
  EXPECT_EQ(gt.numQueries(), 10u);
  EXPECT_EQ(gt.numRefs(), 10u);
  ignored = 99;
  EXPECT_EQ(loadRevisitList(p, 10, 0, &ignored).numPairs(), 5u);
  EXPECT_EQ(ignored, 0u);
}

TEST(RevisitList, RefAfterOrEqualToQueryNamesFileAndLine) {
  auto p = writeFile("after.csv", "query,ref\n5,1\n3,5\n");
  EXPECT_TRUE(has(inputError([&] { loadRevisitList(p, 10, 1); }), "after.csv:3: ref 5 is after query 3"));
  p = writeFile("same.csv", "5,1\n6,2\n4,4\n");
  EXPECT_TRUE(has(inputError([&] { loadRevisitList(p, 10, 1); }), "same.csv:3: ref equals query (4)"));
  p = writeFile("beyond.csv", "5,1\n12,2\n");
  EXPECT_TRUE(has(inputError([&] { loadRevisitList(p, 10, 1); }), "beyond.csv:2: query index 12 is beyond"));
  p = writeFile("wide.csv", "5,1,1,1\n");
  EXPECT_TRUE(has(inputError([&] { loadRevisitList(p, 10, 1); }),
                  "wide.csv:1: expected at most 3 columns (query,ref[,hard]), got 4"));
}

TEST(RevisitList, NoReachablePairIsAnError) {
  auto p = writeFile("near.csv", "5,3\n6,5\n");
  EXPECT_TRUE(has(inputError([&] { loadRevisitList(p, 10, 2); }),
                  "near.csv: no ground-truth pair is reachable with min gap 2"));
  // A gap longer than the sequence leaves nothing either.
  p = writeFile("long_gap.csv", "9,0\n");
  EXPECT_EQ(loadRevisitList(p, 10, 8).numPairs(), 1u);
  EXPECT_TRUE(has(inputError([&] { loadRevisitList(p, 10, 9); }), "reachable with min gap 9"));
  EXPECT_TRUE(has(inputError([&] { loadRevisitList(writeFile("none.csv", "query,ref\n"), 10, 0); }),
                  "none.csv: no ground-truth pairs"));
}

TEST(RevisitList, RequireReachablePairsChecksTheGap) {
  GroundTruth gt(4, 4);
  gt.add(3, 2);
  EXPECT_TRUE(has(inputError([&] { requireReachablePairs(gt, 1, "poses.csv"); }),
                  "poses.csv: no ground-truth pair is reachable with min gap 1"));
  requireReachablePairs(gt, 0, "poses.csv");  // 2 < 3 - 0
  gt.add(3, 1);
  requireReachablePairs(gt, 1, "poses.csv");  // 1 < 3 - 1
  EXPECT_TRUE(has(inputError([&] { requireReachablePairs(gt, 3, "x"); }), "x: no ground-truth pair"));
  EXPECT_TRUE(has(inputError([&] { requireReachablePairs(GroundTruth(), 0, "empty"); }), "empty: no"));

  // From poses: a gap longer than the sequence, or a tiny radius, gives no pair.
  std::vector<Pose2> poses = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0.1, 0, 0}};
  requireReachablePairs(revisitsFromPoses(poses, 0.5, 1, -1), 1, "p");
  EXPECT_NE(inputError([&] { requireReachablePairs(revisitsFromPoses(poses, 0.5, 4, -1), 4, "p"); }), "no error");
  EXPECT_NE(inputError([&] { requireReachablePairs(revisitsFromPoses(poses, 0.01, 1, -1), 1, "p"); }), "no error");
}

}  // namespace
}  // namespace ratvision::datasets
