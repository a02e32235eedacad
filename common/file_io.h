#pragma once

#include <filesystem>
#include <functional>
#include <string>

#include <nlohmann/json.hpp>

namespace ratvision {

/// Writes `content` to `path` through a temporary file in the same folder and
/// a rename, so readers see either the old file or the whole new one.
void writeFileAtomic(const std::filesystem::path& path, const std::string& content);

/// Throws an output error unless `out` is absent, an empty folder, or
/// `force` is set.
void checkOutputFolder(const std::filesystem::path& out, bool force);

/// Fills a temporary sibling folder with `fill` and renames it to `out`
/// (replacing `out` when `force`), so `out` is either absent or complete;
/// on an exception the temporary folder is removed.
void writeFolderAtomically(const std::filesystem::path& out, bool force,
                           const std::function<void(const std::filesystem::path& tmp)>& fill);

/// Reads a whole text file; throws an input error naming the file.
std::string readTextFile(const std::filesystem::path& path);

/// Reads and parses a JSON file; throws a config error naming the file (and
/// the parser's position) when it cannot.
nlohmann::json readJsonFile(const std::filesystem::path& path);

}  // namespace ratvision
