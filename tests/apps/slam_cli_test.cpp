// End-to-end tests of `ratvision slam`: the run folder, the same bytes from
// the same inputs, a replay of a recorded run, bad input, and maps that stay
// finite on degenerate input.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tests/apps/cli_support.h"

namespace {
namespace fs = std::filesystem;
using Json = nlohmann::json;
using namespace ratvision::testing;

const char* const kRunFiles[] = {"experiences.csv", "links.csv", "poses.csv", "loop_closures.csv", "replay.csv", "map.png", "posecells.png"};

// A small synthetic world (160 x 120) on disk, and its options file.
const fs::path& smallWorldConfig() {
  static const fs::path cfg = [] {
    fs::path p = tmpRoot() / "slam_world.json";
    std::ofstream(p) << R"({"width": 160, "height": 120})";
    return p;
  }();
  return cfg;
}

const fs::path& intensityConfig() {
  static const fs::path cfg = [] {
    fs::path p = tmpRoot() / "intensity.json";
    std::ofstream(p) << R"({"descriptor": "intensity_profile", "options": {}, "source": "test"})";
    return p;
  }();
  return cfg;
}

// One slam run on the small world with the intensity profile, both back ends.
fs::path slamRun(const std::string& name, const std::string& more = "") {
  const fs::path out = fresh(name);
  const Result r = run("slam --quiet --synth-config " + smallWorldConfig().string() + " --config " +
                       intensityConfig().string() + " --out " + out.string() + more);
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");  // --quiet: the table on stdout only
  return out;
}

Json withoutTimings(Json j) {
  for (const char* k : {"created", "total_seconds", "command_line"}) j.erase(k);
  for (auto& run : j["runs"]) run.erase("timings");
  return j;
}

TEST(SlamCli, WritesOneFolderPerDescriptorAndBackEndAndTheSameBytesTwice) {
  // The two back ends run side by side on two threads, one after the other on one.
  const fs::path a = slamRun("slam_a", " --threads 2"), b = slamRun("slam_b", " --threads 1");
  const Json ja = Json::parse(slurp(a / "results.json"));
  ASSERT_EQ(ja["runs"].size(), 2u);
  for (const auto& run : ja["runs"]) {
    EXPECT_EQ(run["descriptor"], "intensity");  // the config file's name
    for (const char* k : {"loop_closures", "lc_tp", "lc_fp", "lc_precision", "lc_recall", "experiences", "links",
                          "ate_rmse_m", "ate_max_m"}) {
      EXPECT_TRUE(run["map"].contains(k)) << k;
    }
    for (const char* k : {"loop_closures", "lc_tp", "lc_fp", "lc_precision", "lc_recall"})
      EXPECT_TRUE(run["front_end"].contains(k)) << k;
    const fs::path folder = a / run["folder"].get<std::string>();
    for (const char* f : kRunFiles) {
      ASSERT_TRUE(fs::exists(folder / f)) << folder / f;
      EXPECT_EQ(slurp(folder / f), slurp(b / run["folder"].get<std::string>() / f)) << f;
    }
    // loop_closures.csv lists the map's claims: as many as results.json
    // counts, the true ones as lc_tp, each with a true distance.
    const auto claims = csvRows(folder / "loop_closures.csv");
    EXPECT_EQ(claims.size(), run["map"]["loop_closures"].get<size_t>());
    size_t tp = 0;
    for (const auto& c : claims) {
      ASSERT_EQ(c.size(), 5u);
      tp += c[3] == "1";
      EXPECT_GE(std::stod(c[4]), 0.0);
    }
    EXPECT_EQ(tp, run["map"]["lc_tp"].get<size_t>());
  }
  EXPECT_EQ(ja["runs"][0]["backend"], "posecells");
  EXPECT_EQ(ja["runs"][1]["backend"], "cuf");
  EXPECT_EQ(withoutTimings(ja), withoutTimings(Json::parse(slurp(b / "results.json"))));
}

TEST(SlamCli, AReplayOfARecordedRunWritesTheSameMap) {
  const fs::path a = slamRun("slam_recorded");
  const fs::path world = fresh("slam_world_files");
  ASSERT_EQ(run("synth --quiet --out " + world.string() + " --config " + smallWorldConfig().string()).status, 0);
  const Json ja = Json::parse(slurp(a / "results.json"));
  for (const auto& run_json : ja["runs"]) {
    const std::string folder = run_json["folder"].get<std::string>();
    const fs::path out = fresh("slam_replayed");
    const Result r = run("slam --quiet --replay " + (a / folder / "replay.csv").string() + " --backend " +
                         run_json["backend"].get<std::string>() + " --gt-positions " +
                         (world / "poses.csv").string() + " --gt-radius 0.5 --out " + out.string());
    ASSERT_EQ(r.status, 0) << r.err;
    const Json jr = Json::parse(slurp(out / "results.json"));
    const fs::path replayed = out / jr["runs"][0]["folder"].get<std::string>();
    // synth writes poses.csv with 9 significant digits (%.9g), so the ATE
    // and the true distances of loop_closures.csv agree to that precision;
    // everything else is the same.
    for (const char* f : kRunFiles) {
      if (std::string(f) == "loop_closures.csv") continue;
      EXPECT_EQ(slurp(replayed / f), slurp(a / folder / f)) << folder << "/" << f;
    }
    const std::vector<std::vector<std::string>> lc = csvRows(replayed / "loop_closures.csv"),
                                                want_lc = csvRows(a / folder / "loop_closures.csv");
    ASSERT_EQ(lc.size(), want_lc.size()) << folder;
    ASSERT_FALSE(lc.empty()) << folder;
    for (size_t i = 0; i < lc.size(); ++i) {
      ASSERT_EQ(lc[i].size(), 5u);
      EXPECT_EQ(std::vector(lc[i].begin(), lc[i].begin() + 4), std::vector(want_lc[i].begin(), want_lc[i].begin() + 4));
      EXPECT_NEAR(std::stod(lc[i][4]), std::stod(want_lc[i][4]), 1e-6) << folder << " row " << i;
    }
    Json map = jr["runs"][0]["map"], want = run_json["map"];
    for (const char* k : {"ate_rmse_m", "ate_max_m"}) {
      EXPECT_NEAR(map[k].get<double>(), want[k].get<double>(), 1e-6) << k;
      map.erase(k);
      want.erase(k);
    }
    EXPECT_EQ(map, want);
  }
}

// Every coordinate of experiences.csv and poses.csv is a finite number.
void expectFinite(const fs::path& folder) {
  for (const char* f : {"experiences.csv", "poses.csv"}) {
    const std::string text = slurp(folder / f);
    EXPECT_EQ(text.find("nan"), std::string::npos) << f;
    EXPECT_EQ(text.find("inf"), std::string::npos) << f;
  }
}

TEST(SlamCli, LongStationaryAndUnrecognisedSequencesKeepTheMapFinite) {
  // 3000 frames standing still at template 0; 3000 frames driving and
  // turning with a new template at every frame; 3000 blank frames driving.
  std::string still = "frame,template,vtrans,vrot\n", fresh_views = still, blank = still;
  for (int f = 0; f < 3000; ++f) {
    still += std::to_string(f) + ",0,0,0\n";
    fresh_views += std::to_string(f) + "," + std::to_string(f) + ",1.5,0.3\n";
    blank += std::to_string(f) + (f == 0 ? ",0" : ",blank") + ",2,-0.2\n";
  }
  for (const auto& [name, text] : {std::pair{"still", still}, {"views", fresh_views}, {"blank", blank}}) {
    const fs::path file = writeFile(std::string("replay_") + name + ".csv", text);
    const fs::path out = fresh(std::string("slam_") + name);
    const Result r = run("slam --quiet --replay " + file.string() + " --out " + out.string());
    ASSERT_EQ(r.status, 0) << name << ": " << r.err;
    const Json j = Json::parse(slurp(out / "results.json"));
    for (const auto& run_json : j["runs"]) expectFinite(out / run_json["folder"].get<std::string>());
  }
}

TEST(SlamCli, OdometryNoiseIsAddedToTheInputAndRecorded) {
  const fs::path noise = writeFile("noise.json", R"({"odometry_noise": {"vtrans_sigma": 0.1, "vrot_sigma": 0.05, "seed": 3}})");
  const fs::path clean = slamRun("slam_clean");
  const fs::path noisy = fresh("slam_noisy");
  const Result r = run("slam --quiet --synth-config " + smallWorldConfig().string() + " --config " +
                       intensityConfig().string() + " --backend cuf --slam-config " + noise.string() + " --out " +
                       noisy.string());
  ASSERT_EQ(r.status, 0) << r.err;
  const Json j = Json::parse(slurp(noisy / "results.json"));
  EXPECT_EQ(j["config"]["slam_settings"]["odometry_noise"]["vtrans_sigma"], 0.1);
  const auto a = csvRows(clean / "intensity-cuf" / "replay.csv"), b = csvRows(noisy / "intensity-cuf" / "replay.csv");
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GT(a.size(), 400u);
  EXPECT_EQ(a[0], b[0]);  // frame 0 is kept
  // The same frames and templates; the speed and turn rate moved by noise
  // of the given spread and no bias.
  double sum_t = 0, sq_t = 0, sq_r = 0;
  for (size_t i = 1; i < a.size(); ++i) {
    ASSERT_EQ(a[i][0], b[i][0]);
    ASSERT_EQ(a[i][1], b[i][1]);
    const double dt = std::stod(b[i][2]) - std::stod(a[i][2]), dr = std::stod(b[i][3]) - std::stod(a[i][3]);
    sum_t += dt;
    sq_t += dt * dt;
    sq_r += dr * dr;
  }
  const double n = static_cast<double>(a.size() - 1);
  EXPECT_NEAR(sum_t / n, 0.0, 4 * 0.1 / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(sq_t / n), 0.1, 0.015);
  EXPECT_NEAR(std::sqrt(sq_r / n), 0.05, 0.0075);
  // A replay carries its odometry: noise on it is refused.
  const fs::path out = fresh("slam_noisy_replay");
  const Result rr = run("slam --quiet --replay " + (clean / "intensity-cuf" / "replay.csv").string() +
                        " --slam-config " + noise.string() + " --out " + out.string());
  EXPECT_EQ(rr.status, 3);
  EXPECT_EQ(lines(rr.err), 1u) << rr.err;
  EXPECT_NE(rr.err.find(noise.string() + ": odometry_noise"), std::string::npos) << rr.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST(SlamCli, BadInputIsOneLineNamingItAndLeavesNoFolder) {
  const std::string header = "frame,template,vtrans,vrot\n";
  const fs::path jump = writeFile("jump.csv", header + "0,0,0,0\n1,1,0,0\n2,3,0,0\n");
  const fs::path nan_odo = writeFile("nan.csv", header + "0,0,0,0\n1,0,nan,0\n");
  const fs::path bad_corr = writeFile("bad_corr.json", R"({"experience_map": {"exp_correction": 1.5}})");
  // Odometry files for the small world: rows frame,vtrans,vrot from 0 on,
  // with one row changed, dropped or repeated; the world's own poses with
  // two finite positions whose difference over dt overflows.
  auto velocities = [](int rows, int changed = -1, const std::string& row = "") {
    std::string text = "frame,vtrans,vrot\n";
    for (int f = 0; f < rows; ++f)
      text += (f == changed ? row : std::to_string(f) + ",1.2,0.01") + "\n";
    return text;
  };
  const fs::path short_odo = writeFile("odo_short.csv", velocities(10));
  const fs::path missing_odo = writeFile("odo_missing.csv", velocities(10, 5, "6,1.2,0.01"));
  const fs::path repeated_odo = writeFile("odo_repeated.csv", velocities(10, 6, "5,1.2,0.01"));
  const fs::path nan_csv = writeFile("odo_nan.csv", velocities(10, 7, "7,nan,0.01"));
  const fs::path inf_csv = writeFile("odo_inf.csv", velocities(10, 7, "7,1.2,-inf"));
  const fs::path world = fresh("slam_bad_world");
  ASSERT_EQ(run("synth --quiet --out " + world.string() + " --config " + smallWorldConfig().string()).status,
            0);
  std::string poses = slurp(world / "poses.csv");
  ASSERT_EQ(poses.rfind("frame,x,y,theta\n0,", 0), 0u);
  for (const char* row : {"3,", "4,"}) {
    const size_t at = poses.find(std::string("\n") + row) + 1, end = poses.find('\n', at);
    ASSERT_NE(end, std::string::npos);
    poses.replace(at, end - at, std::string(row) + (row[0] == '3' ? "1e307" : "-1e307") + ",0,0");
  }
  const fs::path far_poses = writeFile("odo_far_poses.csv", poses);
  const std::string frames = std::to_string(lines(poses) - 1);  // the header and one row per frame
  const fs::path long_poses = writeFile("odo_long.csv", slurp(world / "poses.csv") + frames + ",0,0,0\n");
  const fs::path nan_poses = writeFile("odo_nan_poses.csv", "frame,x,y,theta\n0,0,0,0\n1,0,nan,0\n");
  const fs::path small_net = writeFile("small_net.json", R"({"posecells": {"pc_dim_xy": 5}})");
  const fs::path zero_cell = writeFile("zero_cell.json", R"({"posecells": {"pc_cell_x_size": 0}})");
  const fs::path negative_cell = writeFile("negative_cell.json", R"({"posecells": {"pc_cell_x_size": -1}})");
  const std::string synth =
      "--synth-config " + smallWorldConfig().string() + " --config " + intensityConfig().string();
  auto odo = [&](const fs::path& f) { return synth + " --odometry " + f.string(); };
  auto slamConfig = [&](const fs::path& f) { return synth + " --slam-config " + f.string(); };
  struct Case {
    std::string args;
    int status;
    std::string names;
  };
  const Case cases[] = {
      {"--replay " + jump.string(), 4, jump.string() + ":4: template 3"},
      {"--replay " + nan_odo.string(), 4, nan_odo.string() + ":3: odometry is not finite"},
      {"--replay " + jump.string() + " --slam-config " + bad_corr.string(), 3, "exp_correction"},
      {"--backend kalman", 2, "posecells,cuf"},
      {"--slam-preset nope", 3, "unknown back-end preset 'nope'"},
      {"--odometry synthetic --images " + tmpRoot().string() + " --gt x.csv", 3, "--odometry synthetic"},
      {odo(short_odo), 4, short_odo.string() + ": ends at line 11 after frame 9; the sequence has"},
      {odo(missing_odo), 4, missing_odo.string() + ":7: frame 6 where frame 5 was expected"},
      {odo(repeated_odo), 4, repeated_odo.string() + ":8: frame 5 is given twice"},
      {odo(nan_csv), 4, nan_csv.string() + ":9: column 2 'nan' is not a number"},
      {odo(inf_csv), 4, inf_csv.string() + ":9: column 3 '-inf' is not a number"},
      {odo(nan_poses), 4, nan_poses.string() + ":3: column 3 'nan' is not a number"},
      {odo(long_poses), 4,
       long_poses.string() + ":" + std::to_string(lines(poses) + 1) + ": frame index " + frames +
           " is beyond the sequence"},
      {odo(far_poses), 4, far_poses.string() + ":6: the motion from frame 3 is not finite"},
      {slamConfig(small_net), 3,
       small_net.string() + ": posecells: key 'pc_dim_xy' = 5 is smaller than the weight cubes"},
      {slamConfig(zero_cell), 3, zero_cell.string() + ": posecells: key 'pc_cell_x_size' = 0"},
      {slamConfig(negative_cell), 3, negative_cell.string() + ": posecells: key 'pc_cell_x_size' = -1"},
  };
  for (const Case& c : cases) {
    const fs::path out = fresh("slam_bad");
    const Result r = run("slam --quiet " + c.args + " --out " + out.string());
    EXPECT_EQ(r.status, c.status) << c.args << ": " << r.err;
    EXPECT_EQ(lines(r.err), 1u) << r.err;
    EXPECT_NE(r.err.find(c.names), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out)) << c.args;
  }
}

TEST(SlamCli, AReplayThatIsNotARegularFileFailsAtOnce) {
  // A FIFO (nobody writes it: reading would block forever) and /dev/zero
  // (reading would never end): refused before reading, in well under a
  // second, one line naming the file.
  const fs::path fifo = tmpRoot() / "replay_fifo.csv";
  fs::remove(fifo);
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  for (const fs::path& file : {fifo, fs::path("/dev/zero")}) {
    const fs::path out = fresh("slam_not_regular");
    const auto t0 = std::chrono::steady_clock::now();
    const Result r = run("slam --quiet --replay " + file.string() + " --out " + out.string());
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_EQ(r.status, 4) << file << ": " << r.err;
    EXPECT_LT(s, 1.0) << file;
    EXPECT_EQ(lines(r.err), 1u) << r.err;
    EXPECT_NE(r.err.find(file.string()), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out));
  }
}

TEST(SlamCli, AnAbsurdReplaySpeedNamesTheReplayLine) {
  // 1e308 m/s used to end in a config error blaming pc_global_inhib.
  const std::string header = "frame,template,vtrans,vrot\n";
  for (const std::string row : {"2,1,1e308,0", "2,1,0,-1e308"}) {
    const fs::path file = writeFile("replay_fast.csv", header + "0,0,1,0\n1,0,1,0\n" + row + "\n3,1,1,0\n");
    const fs::path out = fresh("slam_fast");
    const Result r = run("slam --quiet --replay " + file.string() + " --out " + out.string());
    EXPECT_EQ(r.status, 4) << r.err;
    EXPECT_EQ(lines(r.err), 1u) << r.err;
    EXPECT_NE(r.err.find(file.string() + ":4: odometry vtrans"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("pc_global_inhib"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out));
  }
}

TEST(SlamCli, AReplayWithoutGroundTruthShowsItsMapScoresAsMissing) {
  const std::string header = "frame,template,vtrans,vrot\n";
  std::string text = header;
  for (int f = 0; f < 200; ++f) text += std::to_string(f) + "," + std::to_string(f % 100) + ",1,0.05\n";
  const fs::path file = writeFile("replay_unscored.csv", text);
  const fs::path out = fresh("slam_unscored");
  const Result r = run("slam --quiet --replay " + file.string() + " --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  size_t rows = 0;
  std::istringstream table(r.out);
  for (std::string line; std::getline(table, line);) {
    if (line.rfind("replay ", 0) != 0) continue;
    std::istringstream cells(line);
    std::vector<std::string> c;
    for (std::string w; cells >> w;) c.push_back(w);
    ASSERT_EQ(c.size(), 9u) << line;
    EXPECT_EQ(c[4], "-") << line;  // map P
    EXPECT_EQ(c[5], "-") << line;  // map R
    EXPECT_EQ(c[7], "-") << line;  // ATE
    ++rows;
  }
  EXPECT_EQ(rows, 2u) << r.out;
}

TEST(SlamCli, ADefaultDescriptorThatCannotRunIsListedAsSkippedAsBenchDoes) {
  // 64x48 frames are too small for ORB's default features: bench says so,
  // and slam says it the same way, in its table and in results.json.
  const fs::path world = config("tiny_world_64x48.json", R"({"width": 64, "height": 48})");
  const fs::path out = fresh("slam_orb_skipped");
  const Result r = run("slam --quiet --backend cuf --synth-config " + world.string() + " --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(has(r.out, "orb                      skipped: orb: 64x48 images are too small")) << r.out;
  const Json results = Json::parse(slurp(out / "results.json"));
  ASSERT_EQ(results.at("skipped").size(), 1u) << results.at("skipped").dump();
  EXPECT_EQ(results["skipped"][0]["descriptor"], "orb");
  EXPECT_TRUE(has(results["skipped"][0]["skipped"].get<std::string>(), "too small"));
}

}  // namespace
