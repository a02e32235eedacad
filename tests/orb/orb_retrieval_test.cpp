// ORB retrieval end to end: one sequence against two traversals on the
// corridor (eval::runBenchmark), the synthetic default of `ratvision bench`,
// and the same bytes from the same inputs whatever the run or thread count.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "datasets/ground_truth.h"
#include "datasets/sequence.h"
#include "eval/benchmark.h"
#include "tests/apps/cli_support.h"
#include "tests/support/shared_data.h"
#include "tests/support/temp_dir.h"

namespace ratvision {
namespace {

namespace fs = std::filesystem;

eval::DescriptorSpec orbDefaults() {
  eval::DescriptorSpec s;
  s.label = "orb";
  s.descriptor = "orb";
  s.source = "defaults";
  return s;
}

double recallAtOne(const eval::Posing& posing) {
  eval::BenchmarkOptions options;
  options.threads = 2;
  const eval::BenchmarkResult r = eval::runBenchmark({orbDefaults()}, posing, options);
  EXPECT_EQ(r.runs.size(), 1u);
  EXPECT_TRUE(r.runs[0].skipped.empty()) << r.runs[0].skipped;
  return r.runs[0].retrieval.recall_at_1;
}

TEST(OrbRetrieval, CorridorAsOneSequenceRecallsAsTwoTraversals) {
  // Reference then query traversal as one sequence of 222 frames, gap 50:
  // query frame 111 + i may match frames before 61 + i, i.e. its references
  // (i - 2 .. i + 2) and earlier query frames. Searching every frame and
  // dropping those within the gap afterwards left almost no candidate
  // (recall@1 0.027 against 0.54 for two traversals).
  const fs::path root = testing::sharedData("corridor-160x120");
  RATVISION_REQUIRE_SHARED_DATA(root / "ref");
  RATVISION_REQUIRE_SHARED_DATA(root / "query");
  auto ref = datasets::openImageFolder(root / "ref");
  auto query = datasets::openImageFolder(root / "query");
  const datasets::GroundTruth gt = datasets::loadMatchList(root / "ground_truth.csv", query->size(), ref->size());
  eval::Posing two;
  two.ref = ref.get();
  two.query = query.get();
  two.gt = &gt;
  const double r_two = recallAtOne(two);

  auto one_seq = datasets::concatenate(datasets::openImageFolder(root / "ref"), datasets::openImageFolder(root / "query"));
  const datasets::GroundTruth one_gt = gt.asOneSequence();
  eval::Posing one;
  one.ref = one_seq.get();
  one.gt = &one_gt;
  one.min_gap = 50;
  const double r_one = recallAtOne(one);
  std::printf("corridor ORB recall@1: one sequence %.4f, two traversals %.4f\n", r_one, r_two);
  RecordProperty("recall_at_1_one_sequence", std::to_string(r_one));
  RecordProperty("recall_at_1_two_traversals", std::to_string(r_two));
  // ORB finds the corridor's places at all: 0.180 on the hard (exact-frame)
  // pairs, the +-2 soft ones set aside; a random ranking gets about 0.01.
  EXPECT_GT(r_two, 0.15);
  EXPECT_NEAR(r_one, r_two, 0.05);
}

nlohmann::json orbRun(const fs::path& out) {
  const nlohmann::json results = nlohmann::json::parse(testing::slurp(out / "results.json"));
  for (const auto& run : results["runs"])
    if (run["label"] == "orb") return run;
  ADD_FAILURE() << "no orb run in " << out;
  return {};
}

TEST(OrbRetrieval, SyntheticDefaultAucIsAtLeastHalf) {
  // What `ratvision bench` runs without data (the synthetic world, one
  // sequence, gap 50), ORB alone. It was 0.072 while the gap's neighbours
  // crowded every eligible template out of the search.
  const fs::path cfg = testing::writeFile("orb.json", R"({"descriptor": "orb"})");
  const fs::path out = testing::fresh("orb-synth-default");
  const testing::Result r = testing::run("bench --quiet --config " + cfg.string() + " --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json run = orbRun(out);
  const double auc = run["retrieval"]["auc"].get<double>();
  std::printf("synthetic default ORB retrieval AUC %.4f, recall@1 %.4f\n", auc,
              run["retrieval"]["recall_at_1"].get<double>());
  RecordProperty("auc", std::to_string(auc));
  EXPECT_GE(auc, 0.5);
}

TEST(OrbRetrieval, SameInputsGiveTheSameBytesWithAnyThreadCount) {
  // A short, small synthetic world (160x120, a frame every 0.3 m), ORB defaults and
  // ORB-SLAM's settings, retrieval and learning: three runs, on 1, 2 and
  // 2 threads, write byte-identical match and template files.
  const fs::path synth = testing::writeFile("synth-short.json", R"({"width": 160, "height": 120, "speed": 0.3})");
  const fs::path cfg = testing::writeFile("orb.json", R"({"descriptor": "orb"})");
  const std::string args = "bench --quiet --preset orb_murartal --config " + cfg.string() +
                           " --synth-config " + synth.string() + " --out ";
  fs::path outs[3];
  const char* threads[3] = {"1", "2", "2"};
  for (int i = 0; i < 3; ++i) {
    outs[i] = testing::fresh("orb-repro-" + std::to_string(i));
    const testing::Result r = testing::run(args + outs[i].string() + " --threads " + threads[i]);
    ASSERT_EQ(r.status, 0) << r.err;
  }
  for (const char* label : {"orb", "orb_murartal"}) {
    for (const char* file : {"matches.csv", "templates.csv"}) {
      const std::string first = testing::slurp(outs[0] / label / file);
      EXPECT_GT(testing::lines(first), 100u) << label << "/" << file;
      for (int i = 1; i < 3; ++i) EXPECT_EQ(testing::slurp(outs[i] / label / file), first) << label << "/" << file << " run " << i;
    }
  }
}

}  // namespace
}  // namespace ratvision
