#pragma once

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

namespace ratvision {

/// Writes `content` to `path` through a temporary file in the same folder and
/// a rename, so readers see either the old file or the whole new one.
void writeFileAtomic(const std::filesystem::path& path, const std::string& content);

/// Reads a whole text file; throws an input error naming the file.
std::string readTextFile(const std::filesystem::path& path);

/// Reads and parses a JSON file; throws a config error naming the file (and
/// the parser's position) when it cannot.
nlohmann::json readJsonFile(const std::filesystem::path& path);

}  // namespace ratvision
