#pragma once

#include <filesystem>
#include <functional>

namespace ratvision {

/// Throws an output error unless `out` is absent, an empty folder, or
/// `force` is set.
void checkOutputFolder(const std::filesystem::path& out, bool force);

/// Fills a temporary sibling folder with `fill` and renames it to `out`
/// (replacing `out` when `force`), so `out` is either absent or complete;
/// on an exception the temporary folder is removed.
void writeFolderAtomically(const std::filesystem::path& out, bool force,
                           const std::function<void(const std::filesystem::path& tmp)>& fill);

}  // namespace ratvision
