// End-to-end tests of the `ratvision` command line: outputs, exit statuses
// and one-line errors for bad input, and no half-written run folder.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "tests/apps/cli_support.h"

namespace {
namespace fs = std::filesystem;
using Json = nlohmann::json;

using namespace ratvision::testing;
const fs::path kTmp = tmpRoot();

// A small synthetic world written to disk, shared by several tests.
const fs::path& smallWorld() {
  static const fs::path dir = [] {
    fs::path d = fresh("world");
    fs::path cfg = kTmp / "small_world.json";
    std::ofstream(cfg) << R"({"width": 160, "height": 120})";
    Result r = run("synth --out " + d.string() + " --config " + cfg.string());
    EXPECT_EQ(r.status, 0) << r.err;
    return d;
  }();
  return dir;
}

// A folder with copies of the first frames of the small world.
fs::path framesFolder(const std::string& name, int n) {
  fs::path d = fresh(name);
  fs::create_directories(d);
  for (int i = 0; i < n; ++i) {
    char file[32];
    std::snprintf(file, sizeof file, "frame_%06d.png", i);
    fs::copy_file(smallWorld() / file, d / file);
  }
  return d;
}

TEST(Cli, DefaultBenchWritesACompleteRunFolder) {
  const fs::path out = fresh("default_run");
  Result r = run("bench --quiet --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("AUC"), std::string::npos);
  const Json j = Json::parse(slurp(out / "results.json"));
  ASSERT_TRUE(j["runs"].is_array());
  ASSERT_GE(j["runs"].size(), 2u);
  for (const auto& run : j["runs"]) {
    for (const char* k : {"descriptor", "preset", "retrieval", "learning", "folder"}) EXPECT_TRUE(run.contains(k)) << k;
    for (const char* k : {"auc", "r_at_100p", "recall_at_1", "recall_at_5", "recall_at_10", "max_f1"})
      EXPECT_TRUE(run["retrieval"][k].is_number()) << k;
    const auto& l = run["learning"];
    EXPECT_EQ(l["tp"].get<int>() + l["fn"].get<int>(), l["expected"].get<int>());
    EXPECT_GT(l["templates"].get<int>(), 0);
    const fs::path f = out / run["folder"].get<std::string>();
    for (const char* file : {"matches.csv", "pr.csv", "templates.csv", "templates.png", "distance.png"})
      EXPECT_TRUE(fs::exists(f / file)) << f / file;
  }
  for (const char* file : {"pr.png", "templates.png", "distance.png"}) EXPECT_TRUE(fs::exists(out / file));
  EXPECT_EQ(j["dataset"]["source"], "synthetic");
  EXPECT_TRUE(j["config"].contains("min_gap"));
  EXPECT_TRUE(j["software"].contains("opencv"));
  EXPECT_TRUE(j.contains("command_line"));
  // The default descriptor finds loops on the default world.
  EXPECT_GT(j["runs"][0]["retrieval"]["auc"].get<double>(), 0.5);
}

TEST(Cli, SyntheticOnDiskMatchesTheInMemoryWorld) {
  const fs::path cfg = kTmp / "small_world.json";
  const fs::path a = fresh("mem_run"), b = fresh("disk_run");
  smallWorld();
  Result ra = run("bench --quiet --preset kyprou2009_indoor --synth-config " + cfg.string() + " --out " + a.string());
  ASSERT_EQ(ra.status, 0) << ra.err;
  Result rb = run("bench --quiet --preset kyprou2009_indoor --images " + smallWorld().string() + " --gt " +
                  (smallWorld() / "ground_truth.csv").string() + " --out " + b.string());
  ASSERT_EQ(rb.status, 0) << rb.err;
  const Json ja = Json::parse(slurp(a / "results.json")), jb = Json::parse(slurp(b / "results.json"));
  EXPECT_EQ(ja["runs"][0]["retrieval"], jb["runs"][0]["retrieval"]);
  EXPECT_EQ(ja["runs"][0]["learning"], jb["runs"][0]["learning"]);
  EXPECT_EQ(slurp(a / "kyprou2009_indoor" / "templates.csv"), slurp(b / "kyprou2009_indoor" / "templates.csv"));
}

TEST(Cli, PositionsGroundTruthEqualsTheWrittenMatchList) {
  // `synth` wrote ground_truth.csv from poses.csv with radius 0.5 m, heading
  // 45 degrees and gap 50: --gt-positions must find the same pairs.
  const fs::path a = fresh("pos_a"), b = fresh("pos_b");
  const std::string common = "bench --quiet --preset kyprou2009_indoor --images " + smallWorld().string();
  Result ra = run(common + " --gt " + (smallWorld() / "ground_truth.csv").string() + " --out " + a.string());
  ASSERT_EQ(ra.status, 0) << ra.err;
  Result rb = run(common + " --gt-positions " + (smallWorld() / "poses.csv").string() +
                  " --gt-radius 0.5 --out " + b.string());
  ASSERT_EQ(rb.status, 0) << rb.err;
  const Json ja = Json::parse(slurp(a / "results.json")), jb = Json::parse(slurp(b / "results.json"));
  EXPECT_GT(ja["dataset"]["ground_truth"]["pairs"].get<int>(), 100);
  EXPECT_EQ(ja["dataset"]["ground_truth"]["pairs"], jb["dataset"]["ground_truth"]["pairs"]);
  EXPECT_EQ(ja["runs"][0]["learning"], jb["runs"][0]["learning"]);
  // A larger radius finds more revisits.
  const fs::path c = fresh("pos_c");
  Result rc = run(common + " --gt-positions " + (smallWorld() / "poses.csv").string() +
                  " --gt-radius 1.5 --out " + c.string());
  ASSERT_EQ(rc.status, 0) << rc.err;
  EXPECT_GT(Json::parse(slurp(c / "results.json"))["dataset"]["ground_truth"]["pairs"].get<int>(),
            ja["dataset"]["ground_truth"]["pairs"].get<int>());
}

TEST(Cli, MissingOrEmptyImageFolder) {
  const fs::path out = fresh("missing_out");
  Result r = run("bench --images /nonexistent/frames --gt /nonexistent/gt.csv --out " + out.string());
  EXPECT_EQ(r.status, 4);
  EXPECT_EQ(lines(r.err), 1u) << r.err;
  EXPECT_NE(r.err.find("/nonexistent/frames"), std::string::npos);
  EXPECT_FALSE(fs::exists(out));
  const fs::path empty = fresh("empty_frames");
  fs::create_directories(empty);
  r = run("bench --images " + empty.string() + " --gt x.csv --out " + out.string());
  EXPECT_EQ(r.status, 4);
  EXPECT_NE(r.err.find("has no images"), std::string::npos);
  EXPECT_FALSE(fs::exists(out));
}

TEST(Cli, UndecodableImageFailsOrIsSkipped) {
  const fs::path frames = framesFolder("bad_frames", 120);
  std::ofstream(frames / "frame_000060.png", std::ios::trunc) << "not a png";
  const fs::path gt = kTmp / "bad_frames_gt.csv";
  std::ofstream(gt) << "query,ref\n110,5\n";
  const fs::path out = fresh("bad_frames_out");
  Result r = run("bench --quiet --images " + frames.string() + " --gt " + gt.string() + " --out " + out.string());
  EXPECT_EQ(r.status, 4);
  EXPECT_NE(r.err.find("frame_000060.png: cannot decode image"), std::string::npos) << r.err;
  EXPECT_EQ(lines(r.err), 1u) << r.err;
  EXPECT_FALSE(fs::exists(out));
  r = run("bench --quiet --skip-bad-frames --images " + frames.string() + " --gt " + gt.string() + " --out " +
          out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  const Json j = Json::parse(slurp(out / "results.json"));
  ASSERT_EQ(j["bad_frames"].size(), 1u);
  EXPECT_EQ(j["bad_frames"][0]["frame"], 60);
}

TEST(Cli, RowsWithinTheGapAreIgnoredCountedAndReported) {
  const fs::path frames = framesFolder("gap_frames", 60);
  const fs::path gt = kTmp / "gap_gt.csv";
  std::ofstream(gt) << "55,1\n40,1\n52,2\n";  // 40-1 and 52-2 lie within the gap of 50
  const fs::path out = fresh("gap_out");
  Result r = run("bench --preset kyprou2009_indoor --images " + frames.string() + " --gt " + gt.string() + " --out " +
                 out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("warning: 2 rows of " + gt.string() + " are within the min gap of 50 frames"), std::string::npos)
      << r.err;
  const Json j = Json::parse(slurp(out / "results.json"));
  EXPECT_EQ(j["dataset"]["ground_truth"]["ignored_within_gap"], 2);
  EXPECT_EQ(j["dataset"]["ground_truth"]["pairs"], 1);
}

TEST(Cli, BadGroundTruthRows) {
  const fs::path frames = framesFolder("gt_frames", 60);
  const fs::path out = fresh("gt_out");
  struct Case {
    const char* text;
    const char* message;
  };
  for (const Case& c : {Case{"query,ref\n55,1\n58,abc\n", "bad_gt.csv:3: column 2 'abc' is not a number"},
                        Case{"55,-1\n", "bad_gt.csv:1: ref index '-1' must be a non-negative integer"},
                        Case{"1,0\n55,60\n", "bad_gt.csv:2: ref index 60 is beyond the sequence (60 frames)"},
                        Case{"55,1\n0,0\n", "bad_gt.csv:2: ref equals query (0)"},
                        Case{"55,1\n3,4\n", "bad_gt.csv:2: ref 4 is after query 3"},
                        Case{"55,10\n", "no ground-truth pair is reachable with min gap 50"}}) {
    const fs::path gt = kTmp / "bad_gt.csv";
    std::ofstream(gt, std::ios::trunc) << c.text;
    Result r = run("bench --quiet --images " + frames.string() + " --gt " + gt.string() + " --out " + out.string());
    EXPECT_EQ(r.status, 4) << c.text;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
    EXPECT_EQ(lines(r.err), 1u);
    EXPECT_FALSE(fs::exists(out));
  }
}

TEST(Cli, BadConfigs) {
  const fs::path frames = framesFolder("cfg_frames", 60);
  const fs::path gt = kTmp / "cfg_gt.csv";
  std::ofstream(gt) << "55,1\n";
  const fs::path out = fresh("cfg_out");
  struct Case {
    const char* json;
    const char* message;
  };
  for (const Case& c : {
           Case{R"({"descriptor": "intensity_profile", "options": {"vt_treshold": 0.1}})",
                "unknown key 'vt_treshold'; valid keys: image_crop_x_min"},
           Case{R"({"descriptor": "intensity_profile", "options": {"template_x_size": "60"}})",
                "key 'template_x_size' must be an integer"},
           Case{R"({"descriptor": "intensity_profile", "options": {"template_y_size": -4}})",
                "key 'template_y_size' = -4 is out of range"},
           Case{R"({"descriptor": "intensity_profile", "options": {"image_crop_x_max": 600}})",
                "key 'image_crop_x_max' = 600 lies outside the image (160x120"},
           Case{R"({"descriptor": "intensity_profile", "options": {"vt_match_threshold": NaN}})", "invalid JSON"},
           Case{R"({"descriptor": "sift"})", "unknown descriptor 'sift'; valid descriptors: intensity_profile"},
       }) {
    const fs::path cfg = kTmp / "bad_config.json";
    std::ofstream(cfg, std::ios::trunc) << c.json;
    Result r = run("bench --quiet --images " + frames.string() + " --gt " + gt.string() + " --config " + cfg.string() +
                   " --out " + out.string());
    EXPECT_EQ(r.status, 3) << c.json;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
    EXPECT_EQ(lines(r.err), 1u) << r.err;
    EXPECT_FALSE(fs::exists(out));
  }
  Result r = run("bench --preset nope --out " + out.string());
  EXPECT_EQ(r.status, 3);
  EXPECT_NE(r.err.find("valid presets:"), std::string::npos);
}

TEST(Cli, ReplacesOnlyRunFoldersAndOnlyWithForce) {
  const fs::path frames = framesFolder("force_frames", 60);
  const fs::path gt = kTmp / "force_gt.csv";
  std::ofstream(gt) << "55,1\n";
  const fs::path out = fresh("force_out");
  fs::create_directories(out);
  std::ofstream(out / "keep.txt") << "mine";
  const std::string args = "bench --quiet --images " + frames.string() + " --gt " + gt.string() + " --out " + out.string();
  // A folder of the user's is never replaced, with or without --force.
  Result r = run(args);
  EXPECT_EQ(r.status, 5);
  EXPECT_NE(r.err.find("not empty (use --force"), std::string::npos) << r.err;
  r = run(args + " --force");
  EXPECT_EQ(r.status, 5);
  EXPECT_NE(r.err.find(out.string() + ": is not a RatVision run folder"), std::string::npos) << r.err;
  EXPECT_EQ(lines(r.err), 1u);
  EXPECT_EQ(slurp(out / "keep.txt"), "mine");
  EXPECT_FALSE(fs::exists(out / "results.json"));
  // A run folder is replaced with --force only.
  fs::remove_all(out);
  ASSERT_EQ(run(args).status, 0);
  const std::string first = slurp(out / ".ratvision-run");
  EXPECT_EQ(run(args).status, 5);
  EXPECT_EQ(slurp(out / ".ratvision-run"), first);
  r = run(args + " --force");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(out / "results.json"));
  EXPECT_NE(slurp(out / ".ratvision-run"), first);
}

TEST(Cli, DescribeWritesTheDescriptorAndItsStages) {
  const fs::path out = fresh("describe");
  const fs::path image = smallWorld() / "frame_000010.png";
  Result r = run("describe " + image.string() + " --preset openratslam_newcollege --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  const Json j = Json::parse(slurp(out / "descriptor.json"));
  EXPECT_EQ(j["descriptor"], "intensity_profile");
  EXPECT_EQ(j["preset"], "openratslam_newcollege");
  EXPECT_EQ(j["options"]["vt_patch_normalisation"], 2);
  EXPECT_EQ(j["value"]["shape"], Json::array({10, 60}));
  ASSERT_EQ(j["value"]["values"].size(), 600u);
  for (const auto& v : j["value"]["values"]) {
    EXPECT_GE(v.get<double>(), 0.0);
    EXPECT_LE(v.get<double>(), 1.0);
  }
  const cv::Mat stages = cv::imread((out / "stages.png").string());
  EXPECT_GT(stages.cols, 400);
  EXPECT_GE(j["stages"].size(), 2u);
  // A bad image and a bad descriptor name fail with one line, and nothing is written.
  const fs::path bad = fresh("describe_bad");
  r = run("describe /nonexistent.png --descriptor intensity_profile --out " + bad.string());
  EXPECT_EQ(r.status, 4);
  EXPECT_NE(r.err.find("/nonexistent.png: cannot read image"), std::string::npos);
  r = run("describe " + image.string() + " --descriptor sift --out " + bad.string());
  EXPECT_EQ(r.status, 3);
  EXPECT_EQ(lines(r.err), 1u);
  EXPECT_FALSE(fs::exists(bad));
}

TEST(Cli, UsageErrorsExitWithTwo) {
  EXPECT_EQ(run("bench --no-such-flag").status, 2);
  EXPECT_EQ(run("").status, 2);
  Result r = run("bench --ref /tmp");
  EXPECT_EQ(r.status, 3);
  EXPECT_NE(r.err.find("--ref and --query go together"), std::string::npos);
}

}  // namespace
