#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <numbers>

#include "common/error.h"
#include "datasets/ground_truth.h"

namespace ratvision::datasets {
namespace {
namespace fs = std::filesystem;

fs::path writeFile(const std::string& name, const std::string& text) {
  fs::path p = fs::temp_directory_path() / ("ratvision_gt_" + name);
  std::ofstream(p) << text;
  return p;
}

std::string inputError(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInput);
    return e.what();
  }
  return "no error";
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

}  // namespace
}  // namespace ratvision::datasets
