// Learning mode reproduces a plain transcription of OpenRatSLAM's
// local-view-cell loop frame by frame, on both store paths. (That the fast
// path equals the exact path everywhere is tests/matching/fast_path_test.cpp
// and tests/eval/store_paths_test.cpp.)
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "datasets/sequence.h"
#include "datasets/synthetic_world.h"
#include "descriptors/descriptor.h"
#include "matching/local_view.h"
#include "matching/template_store.h"

namespace ratvision::matching {
namespace {
using descriptors::DenseDescriptor;

std::vector<DenseDescriptor> describe(datasets::Sequence& seq, const descriptors::Descriptor& d) {
  std::vector<DenseDescriptor> out;
  for (size_t i = 0; i < seq.size(); ++i) out.push_back(std::get<DenseDescriptor>(d.compute(seq.frame(i))));
  return out;
}

descriptors::ShiftedSad sadOf(const descriptors::Descriptor& d) {
  return std::get<descriptors::ShiftedSad>(d.comparison());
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
  const std::vector<DenseDescriptor> views = describe(*seq, *d);
  for (StorePath path : {StorePath::kExact, StorePath::kFast}) {
    TemplateStore store(10, 60, c, path);
    LocalViewCells cells(store, d->matchThreshold());
    ReferenceLocalView ref{60, 10, c.shift, c.step, d->matchThreshold(), {}, {}};
    size_t matched = 0;
    for (size_t f = 0; f < views.size(); ++f) {
      const LearningEvent e = cells.observe(views[f], static_cast<uint32_t>(f));
      ASSERT_EQ(e.template_id, ref.observe(views[f].values)) << toString(path) << " frame " << f;
      matched += e.is_new ? 0 : 1;
    }
    EXPECT_GT(matched, views.size() / 4);  // the loop does match, not only learn
    EXPECT_GT(store.size(), 20u);
  }
}

}  // namespace
}  // namespace ratvision::matching
