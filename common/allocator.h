#pragma once

namespace ratvision {

/// Keeps freed buffers of any size in the heap instead of returning them to
/// the kernel. Each frame allocates and frees image buffers of about 1-4 MB;
/// with glibc's defaults these are mmapped and unmapped every time, and the
/// page faults cost more than the descriptors (the FT profile of a 640x480
/// frame: 36 ms instead of 3.7 ms). Called by the command line and the
/// benchmarks; no effect outside glibc.
void keepLargeBuffersInHeap();

}  // namespace ratvision
