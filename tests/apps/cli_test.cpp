// End-to-end tests of the `ratvision` command line: outputs, exit statuses
// and one-line errors for bad input, and no half-written run folder.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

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

// The default world's revisits, as `synth` writes them: (later, earlier)
// pairs at radius 0.5 m, heading 45 degrees, gap 50, the ground truth of
// the default bench.
const std::map<size_t, std::set<size_t>>& defaultWorldRevisits() {
  static const std::map<size_t, std::set<size_t>> gt = [] {
    const fs::path d = fresh("default_world");
    Result r = run("synth --out " + d.string());
    EXPECT_EQ(r.status, 0) << r.err;
    std::map<size_t, std::set<size_t>> out;
    for (const auto& row : csvRows(d / "ground_truth.csv"))
      out[std::stoul(row[0])].insert(std::stoul(row[1]));
    fs::remove_all(d);
    return out;
  }();
  return gt;
}

// Recomputes every metric of one run of a one-sequence benchmark from its
// matches.csv, pr.csv and templates.csv and the ground truth, with plain
// loops (no project code), and compares with results.json.
void expectMetricsFromTheFiles(const Json& run,
                               const fs::path& folder,
                               const std::map<size_t, std::set<size_t>>& gt,
                               size_t frames,
                               size_t gap) {
  auto isTrue = [&](size_t q, size_t r) { return gt.count(q) && gt.at(q).count(r); };
  auto refEnd = [&](size_t t) { return t > gap ? t - gap : 0; };
  auto reachable = [&](size_t t) { return gt.count(t) && *gt.at(t).begin() < refEnd(t); };
  size_t with_gt = 0;
  for (size_t t = 0; t < frames; ++t) with_gt += reachable(t);

  // Retrieval: the ranked refs of each query.
  std::map<size_t, std::vector<std::pair<size_t, double>>> ranked;
  for (const auto& row : csvRows(folder / "matches.csv")) {
    const size_t q = std::stoul(row[0]), rank = std::stoul(row[1]), ref = std::stoul(row[2]);
    auto& list = ranked[q];
    ASSERT_EQ(rank, list.size() + 1) << "query " << q;
    ASSERT_LT(ref, refEnd(q)) << "query " << q << " matched a frame within the gap";
    list.push_back({ref, std::stod(row[3])});
  }
  const Json& jr = run["retrieval"];
  for (size_t k : {1, 5, 10}) {
    size_t hits = 0;
    for (const auto& [q, list] : ranked) {
      bool hit = false;
      for (size_t i = 0; i < list.size() && i < k; ++i) hit = hit || isTrue(q, list[i].first);
      hits += hit;
    }
    EXPECT_DOUBLE_EQ(jr["recall_at_" + std::to_string(k)].get<double>(),
                     double(hits) / double(with_gt))
        << k;
  }
  EXPECT_EQ(jr["queries"].get<size_t>(), ranked.size());
  EXPECT_EQ(jr["queries_with_gt"].get<size_t>(), with_gt);
  // The operating point is the descriptor's own threshold option.
  const Json& o = run["options"];
  const double threshold = o.contains("vt_match_threshold") ? o["vt_match_threshold"].get<double>()
                           : o.contains("d_max")            ? o["d_max"].get<double>()
                                                            : o["match_threshold"].get<double>();
  EXPECT_EQ(jr["threshold"].get<double>(), threshold);
  size_t tp_at = 0, fp_at = 0;
  std::set<double> distances;
  for (const auto& [q, list] : ranked) {
    distances.insert(list[0].second);
    if (list[0].second <= threshold) (isTrue(q, list[0].first) ? tp_at : fp_at)++;
  }
  EXPECT_DOUBLE_EQ(jr["precision_at_threshold"].get<double>(),
                   tp_at + fp_at ? double(tp_at) / (tp_at + fp_at) : 0.0);
  EXPECT_DOUBLE_EQ(jr["recall_at_threshold"].get<double>(), double(tp_at) / double(with_gt));
  // pr.csv: one point per distinct best distance; AUC from (0, first precision).
  const auto pr = csvRows(folder / "pr.csv");
  ASSERT_EQ(pr.size(), distances.size());
  size_t i = 0;
  double auc = 0, prev_r = 0, prev_p = 0, r100 = 0, f1 = 0;
  for (double d : distances) {
    size_t tp = 0, fp = 0;
    for (const auto& [q, list] : ranked)
      if (list[0].second <= d) (isTrue(q, list[0].first) ? tp : fp)++;
    const double p = double(tp) / double(tp + fp), r = double(tp) / double(with_gt);
    EXPECT_EQ(std::stod(pr[i][0]), d) << i;
    EXPECT_DOUBLE_EQ(std::stod(pr[i][1]), p) << i;
    EXPECT_DOUBLE_EQ(std::stod(pr[i][2]), r) << i;
    if (i == 0) prev_p = p;
    auc += (r - prev_r) * (p + prev_p) / 2;
    prev_r = r;
    prev_p = p;
    if (fp == 0) r100 = r;
    if (p + r > 0) f1 = std::max(f1, 2 * p * r / (p + r));
    ++i;
  }
  EXPECT_NEAR(jr["auc"].get<double>(), auc, 1e-9);
  EXPECT_DOUBLE_EQ(jr["r_at_100p"].get<double>(), r100);
  EXPECT_NEAR(jr["max_f1"].get<double>(), f1, 1e-12);

  // Learning: a frame claims a loop when it matches a template created more
  // than `gap` frames earlier; the claim is true when the frame that created
  // the template is a ground-truth ref of the frame.
  std::map<size_t, size_t> created;
  size_t expected = 0, tp = 0, fp = 0, fn = 0, templates = 0, blank = 0;
  for (const auto& row : csvRows(folder / "templates.csv")) {
    const size_t t = std::stoul(row[0]);
    const bool due = reachable(t);
    expected += due;
    if (row[2] == "blank") {
      ++blank;
      fn += due;
      continue;
    }
    const size_t id = std::stoul(row[1]);
    if (row[2] == "new") {
      created[id] = t;
      ++templates;
      fn += due;
      continue;
    }
    const bool claim = t - created.at(id) > gap;
    const bool correct = claim && isTrue(t, created.at(id));
    if (claim) (correct ? tp : fp)++;
    fn += due && !correct;
  }
  const Json& jl = run["learning"];
  EXPECT_EQ(jl["expected"].get<size_t>(), expected);
  EXPECT_EQ(jl["tp"].get<size_t>(), tp);
  EXPECT_EQ(jl["fp"].get<size_t>(), fp);
  EXPECT_EQ(jl["fn"].get<size_t>(), fn);
  EXPECT_EQ(jl["templates"].get<size_t>(), templates);
  EXPECT_EQ(jl["blank_frames"].get<size_t>(), blank);
  EXPECT_DOUBLE_EQ(jl["precision"].get<double>(), double(tp) / double(tp + fp));
  EXPECT_DOUBLE_EQ(jl["recall"].get<double>(), double(tp) / double(expected));
}

TEST(Cli, DefaultBenchWritesACompleteRunFolder) {
  const fs::path out = fresh("default_run");
  Result r = run("bench --quiet --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("AUC"), std::string::npos);
  const Json j = Json::parse(slurp(out / "results.json"));
  ASSERT_TRUE(j["runs"].is_array());
  ASSERT_GE(j["runs"].size(), 2u);
  const auto& gt = defaultWorldRevisits();
  size_t pairs = 0;
  for (const auto& [q, refs] : gt) pairs += refs.size();
  ASSERT_EQ(j["dataset"]["ground_truth"]["pairs"].get<size_t>(), pairs);  // the same ground truth
  const size_t frames = j["num_queries"].get<size_t>(), gap = j["config"]["min_gap"].get<size_t>();
  EXPECT_EQ(j["num_refs"].get<size_t>(), frames);  // one sequence
  EXPECT_EQ(gap, 50u);
  for (const auto& run : j["runs"]) {
    SCOPED_TRACE(run["label"].get<std::string>());
    for (const char* k : {"descriptor", "preset", "retrieval", "learning", "folder"})
      EXPECT_TRUE(run.contains(k)) << k;
    const fs::path f = out / run["folder"].get<std::string>();
    for (const char* file : {"matches.csv", "pr.csv", "templates.csv", "templates.png", "distance.png"})
      EXPECT_TRUE(fs::exists(f / file)) << f / file;
    expectMetricsFromTheFiles(run, f, gt, frames, gap);
    EXPECT_EQ(csvRows(f / "templates.csv").size(), frames);  // every frame decoded, one event each
  }
  for (const char* file : {"pr.png", "templates.png", "distance.png"}) EXPECT_TRUE(fs::exists(out / file));
  EXPECT_EQ(j["dataset"]["source"], "synthetic");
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
  EXPECT_EQ(j["dataset"]["ground_truth"]["dropped_by_gap"], 2);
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

TEST(Cli, EveryCommandTakesQuiet) {
  // With --quiet, synth and describe print nothing; bench prints only its
  // table (the result); presets still lists (the listing is its output).
  const fs::path cfg = kTmp / "quiet_world.json";
  std::ofstream(cfg) << R"({"width": 64, "height": 48, "laps": 2})";
  const fs::path world = fresh("quiet_synth");
  Result r = run("synth --quiet --out " + world.string() + " --config " + cfg.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, "");
  EXPECT_TRUE(fs::exists(world / "ground_truth.csv"));
  r = run("synth --out " + fresh("loud_synth").string() + " --config " + cfg.string());
  EXPECT_NE(r.out.find("wrote"), std::string::npos);  // without it, the status line
  const fs::path d = fresh("quiet_describe");
  r = run("describe " + (world / "frame_000001.png").string() + " --descriptor intensity_profile --quiet --out " +
          d.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out + r.err, "");
  r = run("presets --quiet");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("openratslam_stlucia"), std::string::npos);
  r = run("bench --quiet --preset kyprou2009_indoor --synth-config " + cfg.string() + " --out " +
          fresh("quiet_bench").string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");
}

// One answer: --store fast and --store exact write the same bytes, every
// descriptor's defaults and every dense preset that fits 160x120 frames, in
// both modes (the distance matrix included).
TEST(Cli, FastAndExactStoresWriteTheSameFiles) {
  const fs::path cfg = kTmp / "small_world.json";
  smallWorld();
  const std::string presets =
      " --preset kyprou2009_indoor --preset milford2012_seqslam --preset openratslam_newcollege"
      " --preset prasser2004_gabor --preset yu2020_ft_profile";
  for (const std::string& which : {std::string(""), presets}) {
    std::map<std::string, fs::path> out;
    for (const char* store : {"fast", "exact"}) {
      out[store] = fresh(std::string("store_") + store);
      Result r = run("bench --quiet --threads 2 --synth-config " + cfg.string() + which + " --store " + store +
                     " --out " + out[store].string());
      ASSERT_EQ(r.status, 0) << r.err;
    }
    const Json jf = Json::parse(slurp(out["fast"] / "results.json"));
    const Json je = Json::parse(slurp(out["exact"] / "results.json"));
    ASSERT_EQ(jf["runs"].size(), je["runs"].size());
    for (size_t i = 0; i < je["runs"].size(); ++i) {
      const Json& rf = jf["runs"][i];
      const Json& re = je["runs"][i];
      SCOPED_TRACE(re["label"].get<std::string>());
      EXPECT_EQ(rf["retrieval"], re["retrieval"]);
      EXPECT_EQ(rf["learning"], re["learning"]);
      const std::string folder = re["folder"].get<std::string>();
      for (const char* file : {"matches.csv", "templates.csv", "pr.csv", "templates.png", "distance.png"}) {
        EXPECT_EQ(slurp(out["fast"] / folder / file), slurp(out["exact"] / folder / file)) << file;
      }
    }
  }
}

TEST(Cli, UsageErrorsExitWithTwo) {
  EXPECT_EQ(run("bench --no-such-flag").status, 2);
  EXPECT_EQ(run("").status, 2);
  Result r = run("bench --ref /tmp");
  EXPECT_EQ(r.status, 3);
  EXPECT_NE(r.err.find("--ref and --query go together"), std::string::npos);
}

}  // namespace
