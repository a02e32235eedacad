#pragma once

// A shifted-SAD comparison for the store tests.
#include "descriptors/descriptor.h"

namespace ratvision::matching::testing {

inline descriptors::ShiftedSad sad(int shift, int step, bool panoramic, double value_max = 1.0) {
  descriptors::ShiftedSad c;
  c.shift = shift;
  c.step = step;
  c.panoramic = panoramic;
  c.value_max = value_max;
  return c;
}

}  // namespace ratvision::matching::testing
