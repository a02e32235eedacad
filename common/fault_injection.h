#pragma once

namespace ratvision {

/// Marks one completed file operation (a folder made, a file written, a
/// rename, a removal). Test hook: when the environment variable
/// RATVISION_TEST_KILL_AFTER_OPS is N > 0, the process kills itself with
/// SIGKILL right after the N-th operation, so tests can check that a kill at
/// any point leaves the old or the new folder complete.
void fileOperationDone();

}  // namespace ratvision
