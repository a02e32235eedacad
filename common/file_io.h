#pragma once

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "common/error.h"

namespace ratvision {

/// Writes `content` to `path` through a temporary file in the same folder and
/// a rename, so readers see either the old file or the whole new one.
void writeFileAtomic(const std::filesystem::path& path, const std::string& content);

/// Reads a whole text file; throws an input error naming the file (missing,
/// unreadable or a directory).
std::string readTextFile(const std::filesystem::path& path);

/// Reads and parses a JSON config file; throws a one-line config error naming
/// the file (and the parser's position) when it cannot: missing, a directory,
/// larger than 1 MB, nested deeper than 64 arrays or objects, or invalid
/// (including numbers out of range such as 1e999). `kind` is the error's
/// kind: a config file by default, ErrorKind::kInput for a file the tool
/// reads as input (a run folder's results.json).
nlohmann::json readJsonFile(const std::filesystem::path& path, ErrorKind kind = ErrorKind::kConfig);

}  // namespace ratvision
