#include "matching/local_view.h"

#include <cstdlib>
#include <limits>

namespace ratvision::matching {

LocalViewCells::LocalViewCells(Store& store, double threshold, descriptors::LearningRules rules)
    : store_(store), threshold_(threshold), rules_(rules) {}

LearningEvent LocalViewCells::observe(const descriptors::DescriptorValue& value, uint32_t frame,
                                      bool blank) {
  LearningEvent e;
  e.frame = frame;
  e.error = std::numeric_limits<double>::infinity();
  if (blank) {
    e.template_id = kBlankTemplate;
    return e;
  }
  std::optional<Match> m;
  std::optional<Match> overall;  // the unsuppressed best
  if (rules_.expectation_window > 0 && previous_best_ >= 0 && store_.size() > 0) {
    // Every template ranked exactly: the first is the unsuppressed best, the
    // first within the window the expected one.
    const auto n = static_cast<uint32_t>(store_.size());
    const std::vector<Match> ranked = store_.best(value, n, n);
    if (!ranked.empty()) overall = ranked[0];
    for (const Match& c : ranked) {
      if (std::llabs(static_cast<int64_t>(c.id) - previous_best_) > rules_.expectation_window) continue;
      m = c;
      break;
    }
  } else {
    m = store_.bestForLearning(value, threshold_);
    overall = m;
  }
  if (m) e.error = m->error;
  if (m && m->error <= threshold_) {
    e.template_id = m->id;
  } else {
    e.template_id = store_.add(value);
    e.is_new = true;
  }
  // The next frame expects the unsuppressed best when it matches, else
  // this frame's own template.
  previous_best_ = (overall && overall->error <= threshold_) ? overall->id : e.template_id;
  return e;
}

std::vector<double> activations(const TemplateStore& store, const PreparedQuery& q, double threshold) {
  std::vector<double> a(store.size(), 0.0);
  for (const Match& m : store.compareAll(q, static_cast<uint32_t>(store.size()))) {
    if (m.error <= threshold) a[m.id] = threshold - m.error;
  }
  return a;
}

std::vector<double> inverseActivations(const std::vector<Match>& errors, size_t num_templates,
                                       double d_max, double epsilon) {
  std::vector<double> a(num_templates, 0.0);
  double sum = 0;
  for (const Match& m : errors) {
    if (m.id < num_templates && m.error <= d_max) {
      a[m.id] = 1.0 / (m.error + epsilon);
      sum += a[m.id];
    }
  }
  if (sum > 0)
    for (double& v : a) v /= sum;
  return a;
}

}  // namespace ratvision::matching
