// MATLAB dbStruct ground truth, on .mat files the tests write with matio.

#include <gtest/gtest.h>

#include "common/error.h"
#include "datasets/gt_formats.h"
#include "tests/datasets/input_error.h"
#include "tests/support/gt_files.h"

namespace ratvision::datasets {
namespace {

using ratvision::testing::DbStructSpec;
using ratvision::testing::has;
using ratvision::testing::inputError;
using ratvision::testing::writeDbStruct;

// Three references on a line 20 m apart, two queries: q1 25 m north of ref a
// (on the threshold: a pair), 32 m from b and 47 m from c; q2 far from all.
DbStructSpec spec() {
  DbStructSpec s;
  s.utm_db = {{500000, 4000000}, {500020, 4000000}, {500040, 4000000}};
  s.utm_q = {{500000, 4000025}, {501000, 4000000}};
  s.db_image = {"000/a.jpg", "000/b.jpg", "001/c.jpg"};
  s.q_image = {"q1.jpg", "q2.jpg"};
  return s;
}

TEST(DbStruct, PairsWithinPosDistThrByImageName) {
  auto p = writeDbStruct("db/names.mat", spec());
  // The folders list the images in another order than dbStruct: names decide.
  DbStructInfo info;
  GroundTruth gt = loadDbStruct(p, {"b.jpg", "c.jpg", "a.jpg"}, {"q2.jpg", "q1.jpg"}, -1, &info);
  EXPECT_EQ(gt.numQueries(), 2u);
  EXPECT_EQ(gt.numRefs(), 3u);
  EXPECT_DOUBLE_EQ(info.radius, 25.0);
  EXPECT_TRUE(info.matched_by_name);
  EXPECT_TRUE(gt.refsOf(0).empty());                      // q2 is 1 km away
  EXPECT_EQ(gt.hardRefsOf(1), std::vector<uint32_t>{2});  // q1: a, 25 m away
  EXPECT_FALSE(gt.hasSoftPairs());
}

TEST(DbStruct, AGivenRadiusReplacesPosDistThr) {
  auto p = writeDbStruct("db/radius.mat", spec());
  DbStructInfo info;
  GroundTruth gt = loadDbStruct(p, {"a.jpg", "b.jpg", "c.jpg"}, {"q1.jpg", "q2.jpg"}, 40, &info);
  EXPECT_EQ(gt.hardRefsOf(0), (std::vector<uint32_t>{0, 1}));  // b at 32 m is in, c at 47 m out
  EXPECT_DOUBLE_EQ(info.radius, 40);
  EXPECT_TRUE(has(inputError([&] { loadDbStruct(p, {"a.jpg"}, {"q1.jpg"}, 24.9); }), "no query is within"));
}

TEST(DbStruct, WithoutNamesTheFolderOrderIsUsedAndCountsMustMatch) {
  DbStructSpec s = spec();
  s.db_image.clear();
  s.q_image.clear();
  s.utm_q.push_back({500040, 4000010});  // 10 m from c, 22.4 m from b
  s.transpose = true;  // N x 2 is read as well (2 x 2 would be read as 2 x N)
  auto p = writeDbStruct("db/nonames.mat", s);
  DbStructInfo info;
  GroundTruth gt = loadDbStruct(p, {"x.png", "y.png", "z.png"}, {"1.png", "2.png", "3.png"}, -1, &info);
  EXPECT_FALSE(info.matched_by_name);
  EXPECT_EQ(gt.hardRefsOf(0), std::vector<uint32_t>{0});
  EXPECT_TRUE(gt.refsOf(1).empty());
  EXPECT_EQ(gt.hardRefsOf(2), (std::vector<uint32_t>{1, 2}));
  EXPECT_TRUE(has(inputError([&] { loadDbStruct(p, {"x.png", "y.png"}, {"1.png", "2.png", "3.png"}, -1); }),
                  "nonames.mat: dbStruct.dbImage has no image names, and its 3 positions do not match the folder's 2 images"));
}

TEST(DbStruct, AFolderImageMissingFromTheNamesIsAnInputError) {
  auto p = writeDbStruct("db/missing.mat", spec());
  EXPECT_TRUE(has(inputError([&] { loadDbStruct(p, {"a.jpg", "d.jpg"}, {"q1.jpg"}, -1); }),
                  "missing.mat: dbStruct.dbImage has no entry for the folder's image 'd.jpg'"));
  // A subset of the names is fine: the folder holds a part of the database.
  GroundTruth gt = loadDbStruct(p, {"c.jpg", "b.jpg"}, {"q1.jpg"}, 40);
  EXPECT_EQ(gt.hardRefsOf(0), std::vector<uint32_t>{1});
  DbStructSpec dup = spec();
  dup.q_image = {"q1.jpg", "sub/q1.jpg"};
  p = writeDbStruct("db/dup.mat", dup);
  EXPECT_TRUE(has(inputError([&] { loadDbStruct(p, {"a.jpg"}, {"q1.jpg"}, -1); }),
                  "dup.mat: dbStruct.qImage names 'q1.jpg' twice (entries 1 and 2)"));
}

TEST(DbStruct, BadFilesNameTheFileAndTheField) {
  auto p = ratvision::testing::writeFile("db/junk.mat", "MATLAB 5.0 MAT-file, but nothing after it");
  EXPECT_TRUE(has(inputError([&] { loadDbStruct(p, {"a.jpg"}, {"q.jpg"}, -1); }), "junk.mat: "));
  p = writeDbStruct("db/othername.mat", spec(), "notDbStruct");
  EXPECT_TRUE(has(inputError([&] { loadDbStruct(p, {"a.jpg"}, {"q1.jpg"}, -1); }), "othername.mat: no variable dbStruct"));
  DbStructSpec s = spec();
  s.pos_dist_thr = -3;
  p = writeDbStruct("db/thr.mat", s);
  EXPECT_TRUE(has(inputError([&] { loadDbStruct(p, {"a.jpg"}, {"q1.jpg"}, -1); }),
                  "thr.mat: dbStruct.posDistThr must be one positive number (metres)"));
  s = spec();
  s.utm_q = {{1, 1}, {2, 2}, {3, 3}};
  p = writeDbStruct("db/count.mat", s);
  EXPECT_TRUE(has(inputError([&] { loadDbStruct(p, {"a.jpg"}, {"q1.jpg"}, -1); }),
                  "count.mat: dbStruct.qImage has 2 names for 3 UTM positions"));
  s = spec();
  s.utm_q = {{501000, 4000000}};
  s.q_image = {"q.jpg"};
  p = writeDbStruct("db/none.mat", s);
  EXPECT_TRUE(has(inputError([&] { loadDbStruct(p, {"a.jpg"}, {"q.jpg"}, -1); }),
                  "none.mat: no query is within posDistThr 25.000000 m of a reference"));
  EXPECT_TRUE(has(inputError([&] { loadDbStruct(ratvision::testing::tmpRoot() / "db/absent.mat", {}, {}, -1); }),
                  "absent.mat: dbStruct file does not exist"));
}

}  // namespace
}  // namespace ratvision::datasets
