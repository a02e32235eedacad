#include "common/fault_injection.h"

#include <csignal>
#include <cstdlib>
#include <string>

namespace ratvision {

void fileOperationDone() {
  static const long limit = [] {
    const char* s = std::getenv("RATVISION_TEST_KILL_AFTER_OPS");
    return s ? std::strtol(s, nullptr, 10) : 0L;
  }();
  static long done = 0;
  if (limit > 0 && ++done == limit) std::raise(SIGKILL);
}

}  // namespace ratvision
