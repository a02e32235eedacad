// The experience map on a scripted back end: hand-computed positions, links
// and relaxation; the association rules at their boundaries.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <functional>
#include <numbers>
#include <random>
#include <string>

#include "common/error.h"
#include "slam/experience_map.h"
#include "tests/slam/plain_relaxation.h"

namespace ratvision::slam {
namespace {

constexpr double kPi = std::numbers::pi;

// A back end whose pose the test sets; distance is Euclidean in x, y.
class ScriptedBackend final : public Backend {
 public:
  Pose2 at;
  std::string name() const override { return "scripted"; }
  void step(const FrameInput&) override {}
  Pose2 pose() const override { return at; }
  double distance(const Pose2& a, const Pose2& b) const override { return std::hypot(a.x - b.x, a.y - b.y); }
  cv::Mat1b image() const override { return {}; }
  Json resolvedOptions() const override { return Json::object(); }
};

FrameInput frame(uint32_t f, uint32_t tmpl, double vtrans = 0.0, double vrot = 0.0, double dt = 1.0) {
  FrameInput in;
  in.frame = f;
  in.template_id = tmpl;
  in.odo = {vtrans, vrot};
  in.dt = dt;
  return in;
}

ExperienceMapOptions noRelaxation() {
  ExperienceMapOptions o;
  o.exp_loops = 0;
  return o;
}

TEST(ExperienceMap, NewViewsMakeExperiencesAlongTheOdometry) {
  // Initial heading 90 degrees: driving 1 m/s for 1 s goes up the y axis;
  // then a quarter turn left (to 180 degrees) and 2 m along -x.
  ExperienceMap map(noRelaxation(), 10);
  ScriptedBackend be;
  EXPECT_EQ(map.step(frame(0, 0), be).action, MapAction::kCreate);
  be.at = {5, 0, 0};
  EXPECT_EQ(map.step(frame(1, 1, 1.0), be).action, MapAction::kCreate);
  be.at = {10, 0, 0};
  const MapStep s = map.step(frame(2, 2, 2.0, kPi / 2), be);
  ASSERT_EQ(map.experiences().size(), 3u);
  const auto& e = map.experiences();
  EXPECT_NEAR(e[0].map.x, 0.0, 1e-12);
  EXPECT_NEAR(e[0].map.y, 0.0, 1e-12);
  EXPECT_NEAR(e[0].map.theta, kPi / 2, 1e-12);
  EXPECT_NEAR(e[1].map.x, 0.0, 1e-12);
  EXPECT_NEAR(e[1].map.y, 1.0, 1e-12);
  EXPECT_NEAR(e[2].map.x, -2.0, 1e-12);
  EXPECT_NEAR(e[2].map.y, 1.0, 1e-12);
  EXPECT_NEAR(std::abs(e[2].map.theta), kPi, 1e-12);
  EXPECT_EQ(e[2].frame, 2u);
  EXPECT_EQ(e[2].template_id, 2u);
  EXPECT_EQ(e[2].backend_pose.x, 10.0);
  ASSERT_EQ(map.links().size(), 2u);
  const Link& l = map.links()[1];  // 1 -> 2: 2 m, travelling 90 degrees left of e1's heading, facing +90
  EXPECT_EQ(l.from, 1u);
  EXPECT_EQ(l.to, 2u);
  EXPECT_NEAR(l.d, 2.0, 1e-12);
  EXPECT_NEAR(l.heading, kPi / 2, 1e-12);
  EXPECT_NEAR(l.facing, kPi / 2, 1e-12);
  EXPECT_DOUBLE_EQ(l.delta_time_s, 1.0);
  EXPECT_FALSE(l.loop_closure);
  EXPECT_EQ(s.experience, 2);
}

TEST(ExperienceMap, ReturningToAViewLinksBackAndRelaxationMovesBothEnds) {
  // Heading 0: e0 at x = 0, e1 at 1, e2 at 2; a metre later, at e0's
  // back-end pose with e0's view: link 2 -> 0 of 1 m. One relaxation pass
  // at 0.5, experiences in id order: 0 -> 1 and 1 -> 2 agree; 2 -> 0 places
  // e0 at x = 3, so e2 moves by (0 - 3) * 0.5 to 0.5 and e0 by the
  // opposite to 1.5.
  ExperienceMapOptions o;
  o.exp_initial_em_deg = 0.0;
  o.exp_loops = 1;
  ExperienceMap map(o, 2);
  ScriptedBackend be;
  map.step(frame(0, 0), be);
  be.at = {3, 0, 0};
  map.step(frame(1, 1, 1.0), be);
  be.at = {6, 0, 0};
  map.step(frame(2, 2, 1.0), be);
  be.at = {0.5, 0, 0};
  const MapStep s = map.step(frame(3, 0, 1.0), be);
  EXPECT_EQ(s.action, MapAction::kLink);
  EXPECT_EQ(s.experience, 0);
  EXPECT_TRUE(s.loop_closure);  // 3 - 0 > gap 2
  ASSERT_EQ(map.links().size(), 3u);
  EXPECT_TRUE(map.links()[2].loop_closure);
  EXPECT_EQ(map.links()[2].from, 2u);
  EXPECT_NEAR(map.links()[2].d, 1.0, 1e-12);
  EXPECT_NEAR(map.experiences()[0].map.x, 1.5, 1e-12);
  EXPECT_NEAR(map.experiences()[1].map.x, 1.0, 1e-12);
  EXPECT_NEAR(map.experiences()[2].map.x, 0.5, 1e-12);
  EXPECT_NEAR(s.map_pose.x, 1.5, 1e-12);  // at e0, nothing travelled since
}

TEST(ExperienceMap, RelaxIsTheSamePassesAsStepMakes) {
  // The loop above, once with 3 passes per frame and once without passes
  // and relax(3) after each frame: the same positions, bit for bit.
  ExperienceMapOptions o;
  o.exp_initial_em_deg = 0.0;
  o.exp_loops = 3;
  ExperienceMapOptions none = o;
  none.exp_loops = 0;
  ExperienceMap a(o, 2), b(none, 2);
  ScriptedBackend be;
  const double at[] = {0, 3, 6, 0.5, 3.2};
  for (uint32_t f = 0; f < 5; ++f) {
    be.at = {at[f], 0, 0};
    const FrameInput in = frame(f, f % 3, 1.0, 0.1);
    a.step(in, be);
    b.step(in, be);
    b.relax(3);
  }
  ASSERT_EQ(a.links().size(), 3u);  // 0 -> 1, 1 -> 2, 2 -> 0; frame 4 goes back to 1 over 0 -> 1
  ASSERT_EQ(a.experiences().size(), b.experiences().size());
  for (size_t i = 0; i < a.experiences().size(); ++i) {
    EXPECT_EQ(a.experiences()[i].map.x, b.experiences()[i].map.x) << i;
    EXPECT_EQ(a.experiences()[i].map.y, b.experiences()[i].map.y) << i;
    EXPECT_EQ(a.experiences()[i].map.theta, b.experiences()[i].map.theta) << i;
  }
  EXPECT_NE(a.experiences()[0].map.x, 0.0);  // relaxation moved it
}

TEST(ExperienceMap, ALinkIsALoopClosureOnlyBeyondTheGap) {
  for (size_t gap : {1u, 2u}) {
    ExperienceMap map(noRelaxation(), gap);
    ScriptedBackend be;
    map.step(frame(0, 0), be);
    be.at = {3, 0, 0};
    map.step(frame(1, 1), be);
    be.at = {0, 0, 0};
    const MapStep s = map.step(frame(2, 0), be);
    EXPECT_EQ(s.action, MapAction::kLink);
    EXPECT_EQ(s.loop_closure, gap == 1) << gap;  // 2 - 0 > gap
  }
}

TEST(ExperienceMap, NoLinkIsMadeTwiceInEitherDirection) {
  // 0 -> 1 exists, so going back 1 -> 0 and forth again adds no link (as
  // OpenRatSLAM's on_create_link), but the map still moves between them.
  ExperienceMap map(noRelaxation(), 0);
  ScriptedBackend be;
  map.step(frame(0, 0), be);
  be.at = {3, 0, 0};
  map.step(frame(1, 1), be);
  for (uint32_t f = 2; f < 6; ++f) {
    be.at = {f % 2 ? 3.0 : 0.0, 0, 0};
    const MapStep s = map.step(frame(f, f % 2), be);
    EXPECT_EQ(s.action, MapAction::kLink) << f;
    EXPECT_EQ(s.experience, f % 2) << f;
  }
  EXPECT_EQ(map.links().size(), 1u);
  EXPECT_EQ(map.experiences().size(), 2u);
}

TEST(ExperienceMap, ThresholdsAreStrictAsInOpenRatSlam) {
  // Same view: a new experience only beyond the threshold (distance 1 =
  // threshold stays). Another experience of the view matches only below
  // the threshold (exactly 1 makes a new experience).
  ExperienceMap map(noRelaxation(), 0);
  ScriptedBackend be;
  map.step(frame(0, 0), be);
  be.at = {1.0, 0, 0};
  EXPECT_EQ(map.step(frame(1, 0), be).action, MapAction::kNone);
  be.at = {1.5, 0, 0};
  EXPECT_EQ(map.step(frame(2, 0), be).action, MapAction::kCreate);  // 1.5 > 1 from e0; e0 itself is 1.5 away
  ASSERT_EQ(map.experiences().size(), 2u);
  be.at = {5, 0, 0};
  map.step(frame(3, 1), be);  // e2
  be.at = {0.5, 0, 0};        // exactly 1 from e1 (1.5), 0.5 from e0
  const MapStep s = map.step(frame(4, 0), be);
  EXPECT_EQ(s.action, MapAction::kLink);
  EXPECT_EQ(s.experience, 0);  // the closer of the two
  be.at = {5, 0, 0};
  map.step(frame(5, 1), be);    // back to e2
  be.at = {2.5, 0, 0};          // exactly 1 from e1, 2.5 from e0
  EXPECT_EQ(map.step(frame(6, 0), be).action, MapAction::kCreate);
}

TEST(ExperienceMap, BlankFramesOnlyIntegrateOdometry) {
  ExperienceMapOptions o = noRelaxation();
  o.exp_initial_em_deg = 0.0;
  ExperienceMap map(o, 0);
  ScriptedBackend be;
  map.step(frame(0, 0), be);
  be.at = {9, 9, 0};
  const MapStep s = map.step(frame(1, matching::kBlankTemplate, 2.0), be);
  EXPECT_EQ(s.action, MapAction::kNone);
  EXPECT_EQ(map.experiences().size(), 1u);
  EXPECT_NEAR(s.map_pose.x, 2.0, 1e-12);
  map.step(frame(2, 1, 1.0), be);
  EXPECT_NEAR(map.experiences()[1].map.x, 3.0, 1e-12);
}

TEST(ExperienceMap, OptionsAreChecked) {
  ExperienceMapOptions o;
  for (double c : {0.0, -0.5, 1.5, std::nan("")}) {
    o.exp_correction = c;
    EXPECT_THROW(o.check("x"), Error) << c;
  }
  o.exp_correction = 1.0;
  EXPECT_NO_THROW(o.check("x"));
  o.exp_delta_pc_threshold = 0.0;
  EXPECT_THROW(o.check("x"), Error);
  o.exp_delta_pc_threshold = 1.0;
  o.exp_loops = -1;
  EXPECT_THROW(o.check("x"), Error);
}

TEST(ExperienceMap, AnglesWrapToMinusPiExclusivePiInclusive) {
  EXPECT_DOUBLE_EQ(wrapAngle(kPi), kPi);
  EXPECT_DOUBLE_EQ(wrapAngle(-kPi), kPi);
  EXPECT_NEAR(wrapAngle(3 * kPi / 2), -kPi / 2, 1e-15);
  EXPECT_NEAR(angleDelta(kPi - 0.1, -kPi + 0.1), 0.2, 1e-12);
  EXPECT_NEAR(angleDelta(-kPi + 0.1, kPi - 0.1), -0.2, 1e-12);
}

// Bit for bit against the plain loop (tests/slam/plain_relaxation.h): map
// `fast` relaxes itself (exp_loops passes after each frame), map `plain`
// has exp_loops 0 and is relaxed by the reference loop after each frame.
// Both see the same frames, so they make the same links as long as their
// positions agree; every experience is compared after every frame.
struct Twin {
  ExperienceMap fast, plain;
  ScriptedBackend be;
  int passes;
  size_t frames = 0;
  uint64_t plain_evaluations = 0;  // link evaluations of the reference loop

  static ExperienceMapOptions without(ExperienceMapOptions o) {
    o.exp_loops = 0;
    return o;
  }
  Twin(const ExperienceMapOptions& o, size_t gap) : fast(o, gap), plain(without(o), gap), passes(o.exp_loops) {}

  // One frame at back-end pose `at`; false (and a failure) once they differ.
  bool step(const FrameInput& in, const Pose2& at) {
    be.at = at;
    const MapStep a = fast.step(in, be), b = plain.step(in, be);
    testing::plainRelax(plain, passes);
    plain_evaluations += static_cast<uint64_t>(passes) * plain.links().size();
    ++frames;
    EXPECT_EQ(a.action, b.action) << "frame " << in.frame;
    EXPECT_EQ(a.experience, b.experience) << "frame " << in.frame;
    return testing::differingExperiences(fast.experiences(), plain.experiences(),
                                         "frame " + std::to_string(in.frame)) == 0 &&
           a.action == b.action && fast.links().size() == plain.links().size();
  }
};

TEST(ExperienceMapRelaxation, AChainOfNewViewsIsBitForBitThePlainLoopAndSettles) {
  // 3000 new views driving and turning: every frame a new experience and a
  // link from the last. The chain agrees with itself to rounding, so most
  // links settle into exact no-ops and are skipped.
  ExperienceMapOptions o;
  Twin t(o, 50);
  for (uint32_t f = 0; f < 3000; ++f) {
    ASSERT_TRUE(t.step(frame(f, f, 1.5, 0.3, 0.1), {f * 2.0, 0, 0})) << f;
  }
  EXPECT_EQ(t.fast.experiences().size(), 3000u);
  EXPECT_LT(t.fast.linkEvaluations() * 20, t.plain_evaluations)
      << t.fast.linkEvaluations() << " of " << t.plain_evaluations;
}

// Laps of `lap` places on a circle, every place a view on the first lap;
// later laps see the views of every `recognised`-th place again (a loop
// closure to the first lap's experience) and new views elsewhere; the
// odometry turns `drift` too fast so that the closures disagree.
void laps(Twin& t, uint32_t lap, uint32_t n_laps, uint32_t recognised, double drift, double dt = 0.1) {
  uint32_t next_template = 0;
  for (uint32_t f = 0; f < lap * n_laps; ++f) {
    const uint32_t p = f % lap;
    const bool seen = f >= lap && p % recognised == 0;
    const uint32_t tmpl = seen ? p : next_template++;
    const double a = 2 * kPi * p / lap, radius = lap / (2 * kPi);
    const Pose2 at{radius * std::cos(a), radius * std::sin(a), 0.0};
    ASSERT_TRUE(t.step(frame(f, tmpl, 1.0 / dt, (1.0 + drift) * 2 * kPi / lap / dt, dt), at)) << f;
  }
}

TEST(ExperienceMapRelaxation, ChainsWithLoopClosuresAreBitForBitThePlainLoop) {
  for (double c : {0.5, 1.0, 0.3}) {
    SCOPED_TRACE("exp_correction " + std::to_string(c));
    ExperienceMapOptions o;
    o.exp_correction = c;
    Twin t(o, 20);
    laps(t, 200, 4, 10, 0.002);
    size_t closures = 0;
    for (const Link& l : t.fast.links()) closures += l.loop_closure;
    EXPECT_GT(closures, 30u);
  }
  // One pass per frame, and 25: the order of passes and frames matters.
  for (int loops : {1, 25}) {
    ExperienceMapOptions o;
    o.exp_loops = loops;
    Twin t(o, 20);
    laps(t, 100, 3, 5, 0.01);
  }
}

TEST(ExperienceMapRelaxation, RandomGraphsAreBitForBitThePlainLoop) {
  // Random views (new or seen) and back-end poses: the map makes, reuses
  // and links experiences at random, including many links at one
  // experience and links back to earlier ones in the order.
  for (uint32_t seed = 1; seed <= 6; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::mt19937 rng(seed);
    ExperienceMapOptions o;
    o.exp_loops = 1 + static_cast<int>(rng() % 12);
    o.exp_correction = std::uniform_real_distribution<double>(0.05, 1.0)(rng);
    o.exp_delta_pc_threshold = 2.0;
    Twin t(o, 5);
    uint32_t templates = 0;
    std::uniform_real_distribution<double> pos(0.0, 6.0), speed(-2.0, 3.0), turn(-1.0, 1.0);
    for (uint32_t f = 0; f < 600; ++f) {
      const uint32_t r = static_cast<uint32_t>(rng() % 10);
      const uint32_t tmpl = templates == 0 || r < 3 ? templates++
                            : r == 9           ? matching::kBlankTemplate
                                               : static_cast<uint32_t>(rng() % templates);
      ASSERT_TRUE(t.step(frame(f, tmpl, speed(rng), turn(rng), 0.1), {pos(rng), pos(rng), 0})) << f;
    }
    EXPECT_GT(t.fast.links().size(), t.fast.experiences().size());  // not a tree
  }
}

TEST(ExperienceMapRelaxation, RelaxAfterStepsWithoutPassesIsThePlainLoop) {
  // exp_loops 0 while the map grows, then relax(n) calls of several sizes
  // (as bench_experience_map does): the dirty set covers every new link.
  ExperienceMapOptions o;
  o.exp_loops = 0;
  ExperienceMap fast(o, 20), plain(o, 20);
  ScriptedBackend be;
  uint32_t next = 0;
  for (uint32_t f = 0; f < 900; ++f) {
    const uint32_t p = f % 300;
    const uint32_t tmpl = f >= 300 && p % 7 == 0 ? p : next++;
    const double a = 2 * kPi * p / 300, radius = 300 / (2 * kPi);
    be.at = {radius * std::cos(a), radius * std::sin(a), 0};
    fast.step(frame(f, tmpl, 10.0, 1.003 * 2 * kPi / 300 / 0.1, 0.1), be);
    plain.step(frame(f, tmpl, 10.0, 1.003 * 2 * kPi / 300 / 0.1, 0.1), be);
    if (f % 97 == 0) {
      fast.relax(static_cast<int>(f % 5));
      testing::plainRelax(plain, static_cast<int>(f % 5));
    }
  }
  for (int passes : {1, 10, 100}) {
    fast.relax(passes);
    testing::plainRelax(plain, passes);
    EXPECT_EQ(testing::differingExperiences(fast.experiences(), plain.experiences(), std::to_string(passes)), 0u);
  }
}

}  // namespace
}  // namespace ratvision::slam
