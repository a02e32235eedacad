#include "matching/local_view.h"

#include <limits>

namespace ratvision::matching {

LearningEvent observe(TemplateStore& store, const descriptors::DenseDescriptor& d, double threshold,
                      uint32_t frame) {
  const PreparedQuery q = store.prepare(d);
  const std::optional<Match> m = store.bestGated(q, threshold);
  LearningEvent e;
  e.frame = frame;
  e.error = m ? m->error : std::numeric_limits<double>::infinity();
  if (m && m->error <= threshold) {
    e.template_id = m->id;
  } else {
    e.template_id = store.add(d);
    e.is_new = true;
  }
  return e;
}

std::vector<double> activations(const TemplateStore& store, const PreparedQuery& q, double threshold) {
  std::vector<double> a(store.size(), 0.0);
  for (const Match& m : store.compareAll(q, static_cast<uint32_t>(store.size()))) {
    if (m.error <= threshold) a[m.id] = threshold - m.error;
  }
  return a;
}

}  // namespace ratvision::matching
