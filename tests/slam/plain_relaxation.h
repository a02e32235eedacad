#pragma once

// The experience map's relaxation as it was written before the dirty set
// (every link in every pass, OpenRatSLAM's iterate), kept as the reference
// that ExperienceMap::relax must match bit for bit.

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "slam/experience_map.h"

namespace ratvision::slam {

struct ExperienceMapTestAccess {
  static std::vector<Experience>& experiences(ExperienceMap& map) { return map.experiences_; }
};

namespace testing {

/// `passes` plain passes over every link of `map`, which must be built with
/// exp_loops 0 and never relax itself (its dirty set is left stale).
inline void plainRelax(ExperienceMap& map, int passes) {
  std::vector<Experience>& experiences = ExperienceMapTestAccess::experiences(map);
  const std::vector<Link>& links = map.links();
  const double c = map.options().exp_correction;
  for (int pass = 0; pass < passes; ++pass) {
    for (Experience& from : experiences) {
      for (uint32_t l : from.links_from) {
        const Link& k = links[l];
        Experience& to = experiences[k.to];
        const double lx = from.map.x + k.d * std::cos(from.map.theta + k.heading);
        const double ly = from.map.y + k.d * std::sin(from.map.theta + k.heading);
        from.map.x += (to.map.x - lx) * c;
        from.map.y += (to.map.y - ly) * c;
        to.map.x -= (to.map.x - lx) * c;
        to.map.y -= (to.map.y - ly) * c;
        const double df = angleDelta(from.map.theta + k.facing, to.map.theta);
        from.map.theta = wrapAngle(from.map.theta + df * c);
        to.map.theta = wrapAngle(to.map.theta - df * c);
      }
    }
  }
}

/// How many experiences differ in any bit of x, y or theta (0: identical);
/// the first difference is reported as a test failure naming `what`.
inline size_t differingExperiences(const std::vector<Experience>& a, const std::vector<Experience>& b,
                                   const std::string& what) {
  if (a.size() != b.size()) {
    ADD_FAILURE() << what << ": " << a.size() << " experiences against " << b.size();
    return a.size() > b.size() ? a.size() : b.size();
  }
  size_t differ = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    const Pose2 &p = a[i].map, &q = b[i].map;
    if (std::bit_cast<uint64_t>(p.x) != std::bit_cast<uint64_t>(q.x) ||
        std::bit_cast<uint64_t>(p.y) != std::bit_cast<uint64_t>(q.y) ||
        std::bit_cast<uint64_t>(p.theta) != std::bit_cast<uint64_t>(q.theta)) {
      if (differ++ == 0) {
        ADD_FAILURE() << what << ": experience " << i << " at (" << p.x << ", " << p.y << ", " << p.theta
                      << ") against (" << q.x << ", " << q.y << ", " << q.theta << ")";
      }
    }
  }
  return differ;
}

}  // namespace testing
}  // namespace ratvision::slam
