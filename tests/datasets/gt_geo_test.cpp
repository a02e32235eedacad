// Two traversals' ground truth from positions: Berton's UTM names, positions
// CSVs in metres or degrees, and the radius search against a plain loop.

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "common/error.h"
#include "datasets/gt_formats.h"
#include "tests/datasets/input_error.h"
#include "tests/support/temp_dir.h"

namespace ratvision::datasets {
namespace {

using ratvision::testing::has;
using ratvision::testing::inputError;
using ratvision::testing::writeFile;

TEST(BertonNames, UtmEastingAndNorthingAreTheFirstTwoFields) {
  const auto utm = utmFromBertonNames(
      {"/d/database/@0543256.96@4178906.70@10@S@37.75591@-122.50816@0@0@0@0@0@@.jpg", "@-1.5@2e3@.jpg"});
  ASSERT_EQ(utm.size(), 2u);
  EXPECT_DOUBLE_EQ(utm[0].x, 543256.96);
  EXPECT_DOUBLE_EQ(utm[0].y, 4178906.70);
  EXPECT_DOUBLE_EQ(utm[1].x, -1.5);
  EXPECT_DOUBLE_EQ(utm[1].y, 2000);
}

TEST(BertonNames, ANameWithoutUtmNamesTheFile) {
  for (const char* bad : {"/d/queries/img001.jpg", "/d/queries/@12.5@north@.jpg", "/d/queries/x@1@2@.jpg",
                          "/d/queries/@1@2.jpg"}) {
    EXPECT_TRUE(has(inputError([&] { utmFromBertonNames({"@1@2@.jpg", bad}); }),
                    std::string(bad) + ": the file name has no UTM position (Berton's layout: @utm_east@utm_north@...@.jpg)"));
  }
}

TEST(PairsWithinRadius, AgreesWithEveryPairCompared) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-200, 200);
  std::vector<Pose2> q(150), r(300);
  for (auto& p : q) p = {u(rng) + 5e5, u(rng) + 4e6, 0};
  for (auto& p : r) p = {u(rng) + 5e5, u(rng) + 4e6, 0};
  r[0] = {q[0].x + 25, q[0].y, 0};  // on the radius: a pair
  for (double radius : {1.0, 25.0, 60.0}) {
    GroundTruth gt = pairsWithinRadius(q, r, radius);
    size_t n = 0;
    for (size_t i = 0; i < q.size(); ++i) {
      for (size_t j = 0; j < r.size(); ++j) {
        const double dx = q[i].x - r[j].x, dy = q[i].y - r[j].y;
        const bool near = dx * dx + dy * dy <= radius * radius;
        n += near;
        EXPECT_EQ(gt.contains(static_cast<uint32_t>(i), static_cast<uint32_t>(j)), near) << i << " " << j;
      }
    }
    EXPECT_EQ(gt.numHardPairs(), n);
    if (radius >= 25) {
      EXPECT_GT(n, 0u);
    }
  }
  EXPECT_TRUE(pairsWithinRadius(q, r, 25).isHard(0, 0));
}

TEST(TraversalPositions, MetresAreReadAsGiven) {
  auto ref = writeFile("pos/ref_m.csv", "frame,x,y\n0,0,0\n1,10,0\n");
  auto query = writeFile("pos/query_m.csv", "frame,x,y\n0,10,0.5\n");
  TraversalPositions t = loadTraversalPositions(ref, 2, query, 1);
  EXPECT_FALSE(t.lat_lon);
  GroundTruth gt = pairsWithinRadius(t.queries, t.refs, 1.0);
  EXPECT_EQ(gt.hardRefsOf(0), std::vector<uint32_t>{1});
}

TEST(TraversalPositions, LatLonHeadersAreDegreesProjectedToMetres) {
  // 0.0002 degrees of latitude is 22.24 m; of longitude at 45 degrees 15.73 m.
  auto ref = writeFile("pos/ref_deg.csv", "frame,lat,lon\n0,45.0000,7.0\n1,45.0002,7.0\n2,45.0,7.0002\n");
  auto query = writeFile("pos/query_deg.csv", "Frame, Latitude, Longitude\n0,45.0,7.0\n");
  TraversalPositions t = loadTraversalPositions(ref, 3, query, 1);
  EXPECT_TRUE(t.lat_lon);
  const double kLat = 6371008.8 * 0.0002 * 3.141592653589793 / 180;
  EXPECT_NEAR(t.refs[1].y - t.queries[0].y, kLat, 1e-6);
  EXPECT_NEAR(t.refs[2].x - t.queries[0].x, kLat * std::cos(45.00005 * 3.141592653589793 / 180), 1e-6);  // about the mean latitude
  EXPECT_EQ(pairsWithinRadius(t.queries, t.refs, 20).hardRefsOf(0), (std::vector<uint32_t>{0, 2}));
  EXPECT_EQ(pairsWithinRadius(t.queries, t.refs, 25).hardRefsOf(0), (std::vector<uint32_t>{0, 1, 2}));
}

TEST(TraversalPositions, MixedUnitsAndPositionsBeyondTheGlobeAreInputErrors) {
  auto deg = writeFile("pos/deg.csv", "frame,lat,lon\n0,45,7\n");
  auto m = writeFile("pos/m.csv", "frame,x,y\n0,45,7\n");
  EXPECT_TRUE(has(inputError([&] { loadTraversalPositions(deg, 1, m, 1); }),
                  "m.csv: header does not name lat,lon but "));
  auto far = writeFile("pos/far.csv", "frame,lat,lon\n0,45,7\n1,95,7\n");
  EXPECT_TRUE(has(inputError([&] { loadTraversalPositions(deg, 1, far, 2); }),
                  "far.csv: frame 1: lat 95.000000, lon 7.000000 is not a position in degrees"));
  auto gap = writeFile("pos/gap.csv", "frame,lat,lon\n0,45,7\n");
  EXPECT_TRUE(has(inputError([&] { loadTraversalPositions(deg, 1, gap, 2); }), "gap.csv: no position for frame 1"));
}

}  // namespace
}  // namespace ratvision::datasets
