// The fast path agrees with the exact path on real and synthetic frames, and
// learning mode reproduces a plain transcription of OpenRatSLAM's
// local-view-cell loop frame by frame.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>

#include "datasets/sequence.h"
#include "datasets/synthetic_world.h"
#include "descriptors/descriptor.h"
#include "descriptors/presets.h"
#include "matching/local_view.h"
#include "matching/template_store.h"
#include "tests/support/shared_data.h"

namespace ratvision::matching {
namespace {
namespace fs = std::filesystem;
using descriptors::DenseDescriptor;

std::vector<DenseDescriptor> describe(datasets::Sequence& seq, const descriptors::Descriptor& d) {
  std::vector<DenseDescriptor> out;
  for (size_t i = 0; i < seq.size(); ++i) out.push_back(std::get<DenseDescriptor>(d.compute(seq.frame(i))));
  return out;
}

descriptors::ShiftedSad sadOf(const descriptors::Descriptor& d) {
  return std::get<descriptors::ShiftedSad>(d.comparison());
}

// Fraction of queries whose fast-path best is the exact best, or a template
// whose exact error is within 1% of the best exact error.
double agreement(const std::vector<DenseDescriptor>& refs, const std::vector<DenseDescriptor>& queries,
                 const descriptors::ShiftedSad& c, size_t min_gap, bool one_sequence) {
  const int rows = refs[0].rows, cols = refs[0].cols;
  TemplateStore exact(rows, cols, c, StorePath::kExact), fast(rows, cols, c, StorePath::kFast);
  for (const auto& r : refs) {
    exact.add(r);
    fast.add(r);
  }
  size_t agree = 0, total = 0;
  for (size_t q = 0; q < queries.size(); ++q) {
    const size_t end = one_sequence ? (q > min_gap ? q - min_gap : 0) : refs.size();
    if (end == 0) continue;
    const auto eq = exact.prepare(queries[q]);
    const Match e = exact.best(eq, static_cast<uint32_t>(end), 1)[0];
    const Match f = fast.best(fast.prepare(queries[q]), static_cast<uint32_t>(end), 1)[0];
    const double e_of_f = exact.compare(eq, f.id).error;
    agree += (f.id == e.id || e_of_f <= 1.01 * e.error) ? 1 : 0;
    ++total;
  }
  return static_cast<double>(agree) / static_cast<double>(total);
}

TEST(FastPathAgreement, SyntheticSequence) {
  auto seq = datasets::openSynthetic(datasets::SynthOptions{});
  for (const char* preset : {"openratslam_newcollege", "kyprou2009_indoor"}) {
    auto d = descriptors::Descriptor::create("intensity_profile", descriptors::findPreset(preset).options);
    auto values = describe(*seq, *d);
    const double a = agreement(values, values, sadOf(*d), 50, true);
    RecordProperty(preset, std::to_string(a));
    EXPECT_GE(a, 0.995) << preset;
  }
  auto d = descriptors::Descriptor::create("intensity_profile", Json::object());
  auto values = describe(*seq, *d);
  EXPECT_GE(agreement(values, values, sadOf(*d), 50, true), 0.995);
}

TEST(FastPathAgreement, Nordland) {
  const fs::path root = testing::sharedData("nordland-64x32");
  RATVISION_REQUIRE_SHARED_DATA(root);
  auto summer = datasets::openImageFolder(root / "summer");
  auto winter = datasets::openImageFolder(root / "winter");
  auto d = descriptors::Descriptor::create("intensity_profile", Json::object());
  auto refs = describe(*summer, *d);
  auto queries = describe(*winter, *d);
  const double a = agreement(refs, queries, sadOf(*d), 0, false);
  RecordProperty("agreement", std::to_string(a));
  EXPECT_GE(a, 0.995);
}

// OpenRatSLAM's LocalViewMatch::compare and on_image_view, written out
// plainly: a global running minimum over templates in id order and offsets
// in ascending order, updated only when strictly smaller, with the mean gate.
struct ReferenceLocalView {
  int X, Y, shift, step;
  double threshold;
  std::vector<std::vector<double>> templates;
  std::vector<double> means;

  static double meanOf(const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return s / static_cast<double>(v.size());
  }
  uint32_t observe(const std::vector<double>& cur) {
    const double cur_mean = meanOf(cur);
    double mindiff = std::numeric_limits<double>::max();
    uint32_t min_template = 0;
    for (size_t k = 0; k < templates.size(); ++k) {
      if (std::abs(cur_mean - means[k]) > threshold + 0.005) continue;
      for (int offset = 0; offset < 2 * shift + 1; offset += step) {
        double cdiff = 0;
        for (int y = 0; y < Y; ++y)
          for (int j = 0; j < X - 2 * shift; ++j)
            cdiff += std::abs(cur[y * X + shift + j] - templates[k][y * X + offset + j]);
        if (cdiff < mindiff) {
          mindiff = cdiff;
          min_template = static_cast<uint32_t>(k);
        }
      }
    }
    const double err = templates.empty() ? std::numeric_limits<double>::max()
                                         : mindiff / (X * Y - 2 * shift * Y);
    if (err <= threshold) return min_template;
    templates.push_back(cur);
    means.push_back(cur_mean);
    return static_cast<uint32_t>(templates.size() - 1);
  }
};

TEST(LearningMode, ReproducesTheOpenRatSlamLoopFrameByFrame) {
  datasets::SynthOptions so;
  so.laps = 2;
  auto seq = datasets::openSynthetic(so);
  auto d = descriptors::Descriptor::create("intensity_profile", Json::object());
  const auto c = sadOf(*d);
  TemplateStore store(10, 60, c, StorePath::kExact);
  LocalViewCells cells(store, d->matchThreshold());
  ReferenceLocalView ref{60, 10, c.shift, c.step, d->matchThreshold(), {}, {}};
  size_t matched = 0;
  for (size_t f = 0; f < seq->size(); ++f) {
    const DenseDescriptor v = std::get<DenseDescriptor>(d->compute(seq->frame(f)));
    const LearningEvent e = cells.observe(v, static_cast<uint32_t>(f));
    ASSERT_EQ(e.template_id, ref.observe(v.values)) << "frame " << f;
    matched += e.is_new ? 0 : 1;
  }
  EXPECT_GT(matched, seq->size() / 4);  // the loop does match, not only learn
  EXPECT_GT(store.size(), 20u);
}

}  // namespace
}  // namespace ratvision::matching
