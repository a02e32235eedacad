// The back-end run's files and scores that need no back end: replay.csv,
// the back-end configuration, and the map's loop-closure counts.
#include "eval/slam_run.h"

#include <gtest/gtest.h>

#include "common/error.h"
#include "datasets/synthetic_world.h"
#include "eval/benchmark.h"
#include "eval/result_files.h"
#include "odometry/odometry_sources.h"
#include "slam/backend.h"
#include "tests/slam/plain_relaxation.h"
#include "tests/support/temp_dir.h"

namespace ratvision::eval {
namespace {

using testing::writeFile;

TEST(Replay, RoundTripsIncludingBlankFrames) {
  std::vector<ReplayRow> rows(4);
  for (uint32_t f = 0; f < 4; ++f) rows[f].frame = f;
  rows[0].template_id = 0;
  rows[1].template_id = 1;
  rows[3].template_id = 0;
  rows[1].odo = {0.1, -1.0 / 3.0};
  rows[2].odo = {2.5, 1e-300};
  const auto path = testing::tmpRoot() / "replay.csv";
  writeReplayCsv(rows, path);
  EXPECT_EQ(testing::slurp(path), "frame,template,vtrans,vrot\n0,0,0,0\n1,1,0.1,-0.3333333333333333\n2,blank,2.5,1e-300\n3,0,0,0\n");
  const auto back = readReplayCsv(path);
  ASSERT_EQ(back.size(), 4u);
  for (size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(back[i].frame, rows[i].frame);
    EXPECT_EQ(back[i].template_id, rows[i].template_id);
    EXPECT_EQ(back[i].odo.vtrans, rows[i].odo.vtrans);
    EXPECT_EQ(back[i].odo.vrot, rows[i].odo.vrot);
  }
}

TEST(Replay, BadRowsNameFileAndLine) {
  const std::string header = "frame,template,vtrans,vrot\n";
  struct Case {
    std::string body, line, what;
  };
  const Case cases[] = {
      {"0,0,0,0\n1,2,0,0\n", ":3:", "jumps above the next new id 1"},  // a jump by two
      {"0,1,0,0\n", ":2:", "jumps above the next new id 0"},           // the first template must be 0
      {"0,0,0,0\n2,1,0,0\n", ":3:", "expected 1"},                     // a missing frame
      {"0,0,0,0\n0,1,0,0\n", ":3:", "expected 1"},                     // a repeated frame
      {"0,0,nan,0\n", ":2:", "not finite"},
      {"0,0,0,inf\n", ":2:", "not finite"},
      {"0,0,0\n", ":2:", "3 fields"},
      {"0,x,0,0\n", ":2:", "template 'x'"},
      {"", ":1:", "no frames"},
      {"0,0,0,0\n\n1,0,0,0\n", ":4:", "an empty line before this row"},  // frame f is on line f + 2
  };
  for (const Case& c : cases) {
    const auto path = writeFile("bad_replay.csv", header + c.body);
    try {
      readReplayCsv(path);
      ADD_FAILURE() << "accepted: " << c.body;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::kInput);
      EXPECT_TRUE(testing::has(e.what(), path.string() + c.line)) << e.what();
      EXPECT_TRUE(testing::has(e.what(), c.what)) << e.what();
    }
  }
}

TEST(SlamSettings, SectionsAreCheckedAndNamed) {
  auto expectConfig = [](const Json& j, const std::string& part) {
    try {
      parseSlamSettings(j, "x", "x.json");
      ADD_FAILURE() << "accepted " << j.dump();
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::kConfig);
      EXPECT_TRUE(testing::has(e.what(), part)) << e.what();
    }
  };
  expectConfig({{"posecell", Json::object()}}, "unknown key 'posecell'");
  expectConfig({{"experience_map", {{"exp_correction", 0}}}}, "x.json: experience_map: key 'exp_correction'");
  expectConfig({{"experience_map", {{"exp_correction", 1.5}}}}, "(0, 1]");
  expectConfig({{"cuf", 3}}, "key 'cuf' must be a JSON object");
  expectConfig(Json::array(), "expected a JSON object");
  const SlamSettings s = parseSlamSettings({{"source", "test"}, {"experience_map", {{"exp_loops", 3}}}}, "x", "x.json");
  EXPECT_EQ(s.source, "test");
  EXPECT_EQ(s.experience_map.exp_loops, 3);
  EXPECT_EQ(s.experience_map.exp_correction, 0.5);
}

FrameRecord at(uint32_t frame, int64_t experience, slam::MapAction action) {
  FrameRecord r;
  r.frame = frame;
  r.map.experience = experience;
  r.map.action = action;
  return r;
}

TEST(MapMetrics, ExperiencesAreScoredAsTemplatesPerFrame) {
  // Frames 0-2 make experiences 0, 1, 2; frames 3-5 are back at 0, 0, 1.
  // Gap 2: frame 3 at e0 (made at 0, 3 > 2) is a claim, true (3, 0) is a
  // pair; frame 4 at e0: claim, its earlier visits 0 and 3, only 0 outside
  // the gap, (4, 0) is not a pair: false; frame 5 at e1 (made at 1): claim,
  // (5, 1) a pair: true. Expected: frames with a pair before t - 2: 3, 5.
  using slam::MapAction;
  SlamRun run;
  run.frames = {at(0, 0, MapAction::kCreate), at(1, 1, MapAction::kCreate), at(2, 2, MapAction::kCreate),
                at(3, 0, MapAction::kLink),   at(4, 0, MapAction::kNone),   at(5, 1, MapAction::kLink)};
  run.frames[3].map.loop_closure = true;
  run.frames[5].map.loop_closure = true;
  run.experiences.resize(3);
  run.links.resize(4);
  datasets::GroundTruth gt(6, 6);
  gt.add(3, 0);
  gt.add(5, 1);
  const MapMetrics m = evaluateMap(run, gt, 2, nullptr);
  EXPECT_EQ(m.lc.expected, 2u);
  EXPECT_EQ(m.loop_closures, 3u);
  EXPECT_EQ(m.lc.tp, 2u);
  EXPECT_EQ(m.lc.fp, 1u);
  EXPECT_DOUBLE_EQ(m.lc.precision, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(m.lc.recall, 1.0);
  EXPECT_EQ(m.loop_closure_links, 2u);
  EXPECT_EQ(m.experiences, 3u);
  EXPECT_EQ(m.links, 4u);
  // The claims themselves, for loop_closures.csv.
  ASSERT_EQ(m.claims.size(), 3u);
  const uint32_t want[3][3] = {{3, 0, 0}, {4, 0, 0}, {5, 1, 1}};  // frame, experience, its frame
  const ClaimVerdict verdict[3] = {ClaimVerdict::kTrue, ClaimVerdict::kFalse, ClaimVerdict::kTrue};
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(m.claims[i].claim.frame, want[i][0]) << i;
    EXPECT_EQ(m.claims[i].claim.template_id, want[i][1]) << i;
    EXPECT_EQ(m.claims[i].claim.template_frame, want[i][2]) << i;
    EXPECT_EQ(m.claims[i].claim.verdict, verdict[i]) << i;
    EXPECT_FALSE(m.claims[i].distance_m) << i;  // no positions
  }
}

TEST(MapMetrics, AClaimCarriesTheTrueDistanceBetweenItsFrames) {
  // Experience 0 made at frame 0 (x 0), experience 1 at frame 1 (x 3);
  // frame 4 (at (3, 4)) claims experience 0: 5 m from frame 0.
  using slam::MapAction;
  SlamRun run;
  run.frames = {at(0, 0, MapAction::kCreate), at(1, 1, MapAction::kCreate), at(2, 1, MapAction::kNone),
                at(3, 1, MapAction::kNone), at(4, 0, MapAction::kLink)};
  run.experiences.resize(2);
  run.experiences[1].frame = 1;
  run.experiences[1].map = {1.0, 0.0, 0.0};
  const std::vector<Pose2> positions = {{0, 0, 0}, {3, 0, 0}, {3, 1, 0}, {3, 2, 0}, {3, 4, 0}};
  datasets::GroundTruth gt(5, 5);
  const MapMetrics m = evaluateMap(run, gt, 2, &positions);
  ASSERT_EQ(m.claims.size(), 1u);
  EXPECT_EQ(m.claims[0].claim.frame, 4u);
  EXPECT_EQ(m.claims[0].claim.template_frame, 0u);
  EXPECT_EQ(m.claims[0].claim.verdict, ClaimVerdict::kFalse);
  ASSERT_TRUE(m.claims[0].distance_m);
  EXPECT_DOUBLE_EQ(*m.claims[0].distance_m, 5.0);
}

TEST(MapMetrics, FramesBeforeTheFirstExperienceAreNoClaims) {
  SlamRun run;
  run.frames = {at(0, -1, slam::MapAction::kNone), at(1, 0, slam::MapAction::kCreate),
                at(2, 0, slam::MapAction::kNone), at(3, 0, slam::MapAction::kNone)};
  datasets::GroundTruth gt(4, 4);
  gt.add(3, 0);
  const MapMetrics m = evaluateMap(run, gt, 1, nullptr);
  EXPECT_EQ(m.lc.expected, 1u);
  EXPECT_EQ(m.loop_closures, 1u);  // frame 3 at e0 (made at 1, 3 - 1 > 1); (3, 1) is no pair
  EXPECT_EQ(m.lc.tp, 0u);
}

TEST(MapMetrics, AnExperienceIsJudgedByTheFrameThatMadeIt) {
  // Experience 0 made at frame 0; frame 3 is at it too (no claim: within
  // gap 1? no: 3 - 0 > 1, a claim, (3, 0) no pair: false). Frame 5 at e0:
  // (5, 3) is a pair, but frame 3 did not make e0: the claim compares frame
  // 5 with frame 0's place, and (5, 0) is no pair: false, not true.
  SlamRun run;
  run.frames = {at(0, 0, slam::MapAction::kCreate), at(1, 1, slam::MapAction::kCreate),
                at(2, 1, slam::MapAction::kNone),   at(3, 0, slam::MapAction::kLink),
                at(4, 1, slam::MapAction::kLink),   at(5, 0, slam::MapAction::kLink)};
  datasets::GroundTruth gt(6, 6);
  gt.add(5, 3);
  gt.add(4, 1, false);  // soft only: frame 4's claim on e1 (made at 1) is set aside
  const MapMetrics m = evaluateMap(run, gt, 1, nullptr);
  ASSERT_EQ(m.claims.size(), 3u);
  EXPECT_EQ(m.claims[0].claim.verdict, ClaimVerdict::kFalse);
  EXPECT_EQ(m.claims[1].claim.verdict, ClaimVerdict::kSoft);
  EXPECT_EQ(m.claims[2].claim.verdict, ClaimVerdict::kFalse);
  EXPECT_EQ(m.lc.tp, 0u);
  EXPECT_EQ(m.lc.fp, 2u);
  EXPECT_EQ(m.lc.soft_claims, 1u);
  EXPECT_EQ(m.lc.expected, 1u);  // frame 5; frame 4's only pair is soft
  EXPECT_EQ(m.loop_closures, 3u);
}

TEST(Replay, TheSyntheticWorldsMapsAreBitForBitThePlainRelaxation) {
  // `ratvision slam`'s input on the small synthetic world (160 x 120,
  // intensity profile, exact odometry), replayed through each back end into
  // two maps: one relaxing itself (the dirty set), one relaxed by the plain
  // loop after every frame. Every experience agrees bit for bit after every
  // frame, and runBackend gives the same map.
  datasets::SynthOptions so;
  so.width = 160;
  so.height = 120;
  datasets::SyntheticWorld world(so);
  const SlamSettings settings = parseSlamSettings(Json::object(), "defaults", "defaults");
  const double dt = 1.0 / settings.odometry.camera_hz;
  const std::vector<odometry::OdometryStep> odo = odometry::syntheticOdometry(world, settings.odometry.camera_hz);
  const size_t n = world.size();
  std::unique_ptr<datasets::Sequence> seq = datasets::openSynthetic(std::move(world));
  const datasets::GroundTruth gt(n, n);
  DescriptorSpec spec;
  spec.label = "intensity";
  spec.descriptor = "intensity_profile";
  BenchmarkOptions bo;
  bo.retrieval = false;
  const BenchmarkResult front = runBenchmark({spec}, Posing{seq.get(), nullptr, &gt, 50}, bo);
  const std::vector<ReplayRow> rows = replayRows(front.runs.at(0).events, odo);
  for (const std::string& name : slam::backendNames()) {
    SCOPED_TRACE(name);
    std::unique_ptr<slam::Backend> backend = slam::Backend::create(name, settings.backendOptions(name), name);
    slam::ExperienceMapOptions none = settings.experience_map;
    none.exp_loops = 0;
    slam::ExperienceMap fast(settings.experience_map, 50), plain(none, 50);
    int64_t largest = -1;
    size_t links_back = 0;
    for (const ReplayRow& row : rows) {
      const slam::FrameInput in = frameInputOf(row, dt, largest);
      backend->step(in);
      const slam::MapStep a = fast.step(in, *backend), b = plain.step(in, *backend);
      slam::testing::plainRelax(plain, settings.experience_map.exp_loops);
      links_back += a.loop_closure;
      ASSERT_EQ(a.action, b.action) << row.frame;
      ASSERT_EQ(slam::testing::differingExperiences(fast.experiences(), plain.experiences(),
                                                   "frame " + std::to_string(row.frame)),
                0u);
    }
    EXPECT_GT(fast.experiences().size(), 100u);
    EXPECT_GT(links_back, 0u);  // the second lap closes loops
    const SlamRun run = runBackend(rows, name, settings, dt, 50);
    EXPECT_EQ(slam::testing::differingExperiences(run.experiences, plain.experiences(), "runBackend"), 0u);
  }
}

TEST(Replay, ABackEndsErrorNamesTheReplayFileAndLine) {
  // Standing still, then at frame 4 a speed whose move over a (huge) frame
  // period overflows: each back end (or the map) fails at that frame, and
  // the error names the replay's row (frame 4 is on line 6).
  std::vector<ReplayRow> rows(6);
  for (uint32_t f = 0; f < 6; ++f) {
    rows[f].frame = f;
    rows[f].template_id = f;
    rows[f].odo = {f == 4 ? 1e5 : 0.0, 0.0};
  }
  const SlamSettings settings = parseSlamSettings(Json::object(), "defaults", "defaults");
  for (const std::string& name : slam::backendNames()) {
    try {
      runBackend(rows, name, settings, 1e304, 5, "dir/r.csv");
      ADD_FAILURE() << name << ": no error";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::kInput) << e.what();
      EXPECT_EQ(std::string(e.what()).rfind("dir/r.csv:6: frame 4: ", 0), 0u) << name << ": " << e.what();
    }
    EXPECT_THROW(runBackend(rows, name, settings, 1e304, 5), Error);  // without a file: the back end's own error
  }
  // Beyond 1e6 (m/s or rad/s) the replay is refused as it is read.
  const std::string header = "frame,template,vtrans,vrot\n";
  for (const std::string row : {"1,1,1e308,0", "1,1,0,-1e308", "1,1,1000001,0", "1,1,-1e7,0"}) {
    const auto path = writeFile("fast_replay.csv", header + "0,0,0,0\n" + row + "\n");
    try {
      readReplayCsv(path);
      ADD_FAILURE() << "accepted: " << row;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::kInput);
      EXPECT_TRUE(testing::has(e.what(), path.string() + ":3: odometry vtrans")) << e.what();
      EXPECT_TRUE(testing::has(e.what(), "beyond 1e6")) << e.what();
    }
  }
  EXPECT_EQ(readReplayCsv(writeFile("fast_replay.csv", header + "0,0,1e6,-1e6\n")).size(), 1u);  // the bound itself
}

}  // namespace
}  // namespace ratvision::eval
