#include "common/allocator.h"

#include <cstdlib>  // defines __GLIBC__ on glibc systems

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace ratvision {

void keepLargeBuffersInHeap() {
#if defined(__GLIBC__)
  // 16 MB: glibc refuses an mmap threshold above 32 MB on 64-bit systems.
  mallopt(M_MMAP_THRESHOLD, 16 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
  mallopt(M_TOP_PAD, 64 << 20);
#endif
}

}  // namespace ratvision
