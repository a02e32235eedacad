// End-to-end tests of the sequence stage in `ratvision bench`: the presets
// on the real Nordland section, the options recorded in results.json, and
// bad sequence options as one line naming the file and key.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tests/apps/cli_support.h"
#include "tests/support/shared_data.h"

namespace {
namespace fs = std::filesystem;
using Json = nlohmann::json;
using namespace ratvision::testing;

// Summer against winter: single images fail (AUC below 0.1), sequences of
// the same distances do not.
TEST(SequenceCli, NordlandSequencesOutscoreSingleImagesAndTheStageIsRecorded) {
  const fs::path root = sharedData("nordland-64x32");
  RATVISION_REQUIRE_SHARED_DATA(root);
  const fs::path out = fresh("sequence_nordland");
  const Result r = run("bench --quiet --ref " + (root / "summer").string() + " --query " + (root / "winter").string() +
                       " --gt " + (root / "ground_truth.csv").string() +
                       " --preset milford2012_seqslam --preset openseqslam --preset openseqslam2 --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  const Json j = Json::parse(slurp(out / "results.json"));
  ASSERT_EQ(j["runs"].size(), 3u);
  const Json& single = j["runs"][0];
  EXPECT_TRUE(single["sequence"].is_null());
  EXPECT_LT(single["retrieval"]["auc"].get<double>(), 0.1);
  for (size_t i : {1u, 2u}) {
    const Json& run = j["runs"][i];
    EXPECT_GT(run["retrieval"]["auc"].get<double>(), 0.7) << run["label"];
    EXPECT_GT(run["retrieval"]["recall_at_1"].get<double>(), 0.7) << run["label"];
    for (const char* k : {"method", "ds", "vmin", "vmax", "v_step", "contrast_window", "uniqueness_window", "threshold"})
      EXPECT_TRUE(run["sequence"].contains(k)) << k;
  }
  EXPECT_EQ(j["runs"][1]["sequence"]["method"], "openseqslam");
  EXPECT_EQ(j["runs"][2]["sequence"]["method"], "traj");
  EXPECT_EQ(j["runs"][2]["sequence"]["ds"], 15);
}

TEST(SequenceCli, BadSequenceOptionsAreOneLineNamingTheFileAndKey) {
  const fs::path world = config("sequence_world.json", R"({"width": 160, "height": 120, "loop_width": 5.0, "loop_height": 4.0})");
  struct Case {
    std::string json, message;
  };
  const Case cases[] = {
      {R"({"descriptor": "intensity_profile", "sequence": {"ds": 0}})", ": sequence: key 'ds' = 0 is out of range [2, 10000]"},
      {R"({"descriptor": "intensity_profile", "sequence": {"vmin": 1.5}})", ": sequence: key 'vmin' = 1.5 is above 'vmax' = 1.2"},
      {R"({"descriptor": "intensity_profile", "sequence": {"dss": 3}})", ": sequence: unknown key 'dss'"},
      {R"({"descriptor": "intensity_profile", "sequence": 10})", ": key 'sequence' must be an object"},
      {R"({"descriptor": "intensity_profile", "sequence": {"uniqueness_window": 100000}})",
       ": sequence: key 'uniqueness_window' = 100000 is larger than the data's"},
      {R"({"descriptor": "orb", "sequence": {}})", ": sequence: sequence matching needs a dense descriptor; 'orb' compares feature sets"},
  };
  int i = 0;
  for (const Case& c : cases) {
    const fs::path cfg = tmpRoot() / ("sequence_bad_" + std::to_string(i++) + ".json");
    std::ofstream(cfg, std::ios::trunc) << c.json;
    const fs::path out = fresh("sequence_bad_out");
    const Result r = run("bench --quiet --synth-config " + world.string() + " --config " + cfg.string() + " --out " + out.string());
    EXPECT_EQ(r.status, 3) << c.json << "\n" << r.err;
    EXPECT_NE(r.err.find(cfg.string() + c.message), std::string::npos) << r.err;
    EXPECT_EQ(lines(r.err), 1u) << r.err;
    EXPECT_FALSE(fs::exists(out)) << c.json;
    EXPECT_EQ(leftovers(tmpRoot()), "") << c.json;
  }
}

// --sequence adds, after every dense descriptor's run, the same run with
// the sequence stage; feature sets (ORB) get none.
TEST(SequenceCli, SequenceFlagAddsAStageToEveryDenseDescriptor) {
  const fs::path world = config("sequence_world.json", R"({"width": 160, "height": 120, "loop_width": 5.0, "loop_height": 4.0})");
  const fs::path file = config("my_seq.json", R"({"method": "cone", "ds": 8})");
  const fs::path out = fresh("sequence_flag");
  const Result r = run("bench --quiet --synth-config " + world.string() + " --sequence openseqslam2 --sequence " +
                       file.string() + " --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  const Json j = Json::parse(slurp(out / "results.json"));
  std::vector<std::string> labels;
  for (const auto& run : j["runs"]) labels.push_back(run["label"]);
  EXPECT_EQ(labels, (std::vector<std::string>{"intensity_profile", "intensity_profile+openseqslam2",
                                               "intensity_profile+my_seq", "ft_profile", "ft_profile+openseqslam2",
                                               "ft_profile+my_seq", "gabor_grid", "gabor_grid+openseqslam2",
                                               "gabor_grid+my_seq", "orb"}));
  EXPECT_EQ(j["runs"][1]["sequence"]["method"], "traj");
  EXPECT_EQ(j["runs"][2]["sequence"]["method"], "cone");
  EXPECT_EQ(j["runs"][2]["sequence"]["ds"], 8);
  EXPECT_EQ(j["runs"][2]["options"], j["runs"][0]["options"]);  // the same descriptor
  for (const char* bad : {"milford2012_seqslam", "nonexistent_seq.json"}) {
    const Result e = run("bench --quiet --synth-config " + world.string() + " --sequence " + bad + " --out " +
                         fresh("sequence_flag_bad").string());
    EXPECT_NE(e.status, 0) << bad;
    EXPECT_EQ(lines(e.err), 1u) << e.err;
    EXPECT_NE(e.err.find(bad), std::string::npos) << e.err;
    EXPECT_FALSE(fs::exists(tmpRoot() / "sequence_flag_bad")) << bad;
  }
  // Runs that differ only in the descriptor's threshold share one retrieval;
  // each is scored at its sequence stage's threshold, not its descriptor's.
  const fs::path shared = fresh("sequence_flag_shared");
  const Result s = run("bench --quiet --synth-config " + world.string() +
                       " --preset kyprou2009_indoor --preset kyprou2009_outdoor --sequence openseqslam --out " + shared.string());
  ASSERT_EQ(s.status, 0) << s.err;
  const Json js = Json::parse(slurp(shared / "results.json"));
  ASSERT_EQ(js["runs"].size(), 4u);
  EXPECT_EQ(js["runs"][3]["label"], "kyprou2009_outdoor+openseqslam");
  EXPECT_EQ(js["runs"][1]["retrieval"]["threshold"], 0.9);
  EXPECT_EQ(js["runs"][3]["retrieval"]["threshold"], 0.9);
  EXPECT_EQ(js["runs"][2]["retrieval"]["threshold"], 0.1);  // kyprou2009_outdoor's own
  const fs::path typo = config("typo_seq.json", R"({"method": "traj", "d_s": 15})");
  const Result e = run("bench --quiet --synth-config " + world.string() + " --sequence " + typo.string());
  EXPECT_EQ(e.status, 3);
  EXPECT_NE(e.err.find(typo.string() + ": unknown key 'd_s'"), std::string::npos) << e.err;
}

}  // namespace
