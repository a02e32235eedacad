// `bench` on two tiny traversals with each of the field's ground-truth
// formats (docs/ground-truth.md): what results.json records, and the config
// errors of flags that do not go together.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tests/apps/cli_support.h"
#include "tests/support/gt_files.h"

namespace {
namespace fs = std::filesystem;
using Json = nlohmann::json;
using namespace ratvision::testing;

constexpr int kFrames = 4;

// Frame i of a route: smooth random images, the query a noisy copy.
cv::Mat scene(int i, bool query) {
  cv::Mat m(120, 160, CV_8UC3);
  cv::RNG rng(100 + i);
  rng.fill(m, cv::RNG::UNIFORM, 0, 255);
  cv::Mat small;
  cv::resize(m, small, {16, 12});
  cv::resize(small, m, {160, 120});
  if (query) {
    cv::Mat noise(m.size(), m.type());
    cv::RNG(7 + i).fill(noise, cv::RNG::UNIFORM, 0, 20);
    m += noise;
  }
  return m;
}

// names[i] is frame i's file name.
fs::path folder(const fs::path& dir, const std::vector<std::string>& names, bool query) {
  fs::create_directories(dir);
  for (size_t i = 0; i < names.size(); ++i) cv::imwrite((dir / names[i]).string(), scene(static_cast<int>(i), query));
  return dir;
}

std::vector<std::string> numbered(const std::string& prefix) {
  std::vector<std::string> out;
  for (int i = 0; i < kFrames; ++i) out.push_back(prefix + std::to_string(i) + ".png");
  return out;
}

struct Traversals {
  fs::path ref, query;
};
const Traversals& traversals() {
  static const Traversals t = [] {
    const fs::path d = fresh("gt_cli_frames");
    return Traversals{folder(d / "ref", numbered("r"), false), folder(d / "query", numbered("q"), true)};
  }();
  return t;
}

std::string bench(const std::string& args, const fs::path& out) {
  const fs::path intensity =
      config("intensity.json", R"({"descriptor": "intensity_profile", "options": {}, "source": "test"})");
  return "bench --quiet --config " + intensity.string() + " " + args + " --out " + out.string();
}

Json groundTruthOf(const fs::path& out) { return Json::parse(slurp(out / "results.json"))["dataset"]["ground_truth"]; }

std::string refQuery() { return "--ref " + traversals().ref.string() + " --query " + traversals().query.string(); }

TEST(GtFormatsCli, VprTutorialNpz) {
  std::vector<std::vector<int>> hard(kFrames, std::vector<int>(kFrames, 0)), soft = hard;
  for (int i = 0; i < kFrames; ++i) {
    hard[i][i] = 1;
    soft[i][i] = 1;
    if (i > 0) soft[i - 1][i] = 1;
  }
  const fs::path gt = writeNpz("gt_cli/GT.npz", {{"GThard.npy", boolNpy(hard)}, {"GTsoft.npy", boolNpy(soft)}});
  const fs::path out = fresh("gt_cli/npz_run");
  const Result r = run(bench(refQuery() + " --gt " + gt.string(), out));
  ASSERT_EQ(r.status, 0) << r.err;
  const Json g = groundTruthOf(out);
  EXPECT_EQ(g["from"], "vpr_tutorial_npz");
  EXPECT_EQ(g["file"], gt.string());
  EXPECT_EQ(g["pairs"], 2 * kFrames - 1);
  // (queries, refs) is the wrong shape of a non-square pair of folders: an input error, one line.
  const fs::path bad = writeNpz("gt_cli/bad.npz", {{"GThard.npy", boolNpy({{1, 0}, {0, 1}})}});
  const Result rb = run(bench(refQuery() + " --gt " + bad.string(), fresh("gt_cli/bad_run")));
  EXPECT_EQ(rb.status, 4) << rb.err;
  EXPECT_TRUE(has(rb.err, "bad.npz: GThard.npy: shape (2, 2) is not (references, queries) = (4, 4)"));
}

TEST(GtFormatsCli, MatlabDbStruct) {
  DbStructSpec s;
  for (int i = 0; i < kFrames; ++i) {
    s.utm_db.push_back({500000.0 + 100 * i, 4e6});
    s.utm_q.push_back({500000.0 + 100 * (kFrames - 1 - i), 4e6 + 10});  // the queries in reverse
  }
  s.db_image = numbered("r");
  s.q_image = numbered("q");
  const fs::path gt = writeDbStruct("gt_cli/pitts.mat", s);
  const fs::path out = fresh("gt_cli/mat_run");
  const Result r = run(bench(refQuery() + " --gt " + gt.string(), out));
  ASSERT_EQ(r.status, 0) << r.err;
  const Json g = groundTruthOf(out);
  EXPECT_EQ(g["from"], "matlab_dbstruct");
  EXPECT_EQ(g["radius_m"], 25.0);
  EXPECT_EQ(g["images_matched_by"], "name");
  EXPECT_EQ(g["pairs"], kFrames);
  // --gt-radius replaces posDistThr.
  const Result r2 = run(bench(refQuery() + " --gt " + gt.string() + " --gt-radius 150", fresh("gt_cli/mat_run2")));
  ASSERT_EQ(r2.status, 0) << r2.err;
  EXPECT_EQ(groundTruthOf(tmpRoot() / "gt_cli/mat_run2")["pairs"], 3 * kFrames - 2);
}

TEST(GtFormatsCli, BertonLayoutAndTwoPositionFiles) {
  const fs::path dir = fresh("gt_cli/berton");
  std::vector<std::string> db, q;
  for (int i = 0; i < kFrames; ++i) {
    char name[64];
    std::snprintf(name, sizeof name, "@%d.00@4000000.00@10@S@@.png", 500000 + 30 * i);
    db.push_back(name);
    std::snprintf(name, sizeof name, "@%d.00@4000000.00@10@S@@.png", 500000 + 30 * i + 20);
    q.push_back(name);
  }
  folder(dir / "database", db, false);
  folder(dir / "queries", q, true);
  const fs::path out = fresh("gt_cli/berton_run");
  const Result r = run(bench("--berton " + dir.string(), out));
  ASSERT_EQ(r.status, 0) << r.err;
  Json g = groundTruthOf(out);
  EXPECT_EQ(g["from"], "berton_utm");
  EXPECT_EQ(g["radius_m"], 25.0);
  EXPECT_EQ(g["pairs"], 2 * kFrames - 1);  // 20 m to its own ref, 10 m to the next

  std::string ref_csv = "frame,lat,lon\n", query_csv = "frame,lat,lon\n";
  for (int i = 0; i < kFrames; ++i) {
    ref_csv += std::to_string(i) + "," + std::to_string(45 + 0.001 * i) + ",7\n";   // 111 m apart
    query_csv += std::to_string(i) + "," + std::to_string(45 + 0.001 * i + 0.0001) + ",7\n";  // 11 m on
  }
  const fs::path rp = writeFile("gt_cli/ref_pos.csv", ref_csv), qp = writeFile("gt_cli/query_pos.csv", query_csv);
  const fs::path pos_out = fresh("gt_cli/pos_run");
  const Result rp_run = run(bench(refQuery() + " --gt-positions-ref " + rp.string() + " --gt-positions-query " + qp.string(), pos_out));
  ASSERT_EQ(rp_run.status, 0) << rp_run.err;
  g = groundTruthOf(pos_out);
  EXPECT_EQ(g["from"], "positions");
  EXPECT_EQ(g["units"], "degrees");
  EXPECT_EQ(g["radius_m"], 25.0);
  EXPECT_EQ(g["pairs"], kFrames);
}

TEST(GtFormatsCli, FlagsThatDoNotGoTogetherAreConfigErrors) {
  const std::string rq = refQuery();
  const struct {
    std::string args, message;
  } cases[] = {
      {"--berton /x --gt a.csv", "--berton reads the ground truth from the file names; leave out --gt"},
      {"--berton /x --ref /y", "--berton sets the reference and query folders"},
      {rq + " --gt-positions-ref a.csv", "--gt-positions-ref and --gt-positions-query go together"},
      {"--images /x --gt-positions-ref a.csv --gt-positions-query b.csv", "are for two traversals"},
      {rq + " --gt a.csv --gt-positions-ref a.csv --gt-positions-query b.csv", "give --gt or --gt-positions-ref/--gt-positions-query, not both"},
      {rq + " --gt GT.npz --gt-radius 5", "--gt-radius applies to positions, dbStruct (.mat) and --berton"},
      {"--images /x --gt GT.npz", ".npz and .mat ground truth are for two traversals"},
      {rq, "real data needs ground truth"},
  };
  for (const auto& c : cases) {
    const Result r = run(bench(c.args, fresh("gt_cli/never")));
    EXPECT_EQ(r.status, 3) << c.args << ": " << r.err;
    EXPECT_TRUE(has(r.err, c.message)) << c.args;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
}

}  // namespace
