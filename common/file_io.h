#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "common/error.h"

namespace ratvision {

/// Largest config file, results.json or other JSON document read whole (1 MB).
inline constexpr std::uintmax_t kMaxConfigBytes = 1 << 20;
/// Largest text file read whole: CSVs, trial logs, replays (1 GiB).
inline constexpr std::uintmax_t kMaxTextBytes = std::uintmax_t{1} << 30;
/// Deepest nesting of arrays and objects accepted in any JSON the tool reads.
inline constexpr int kMaxJsonDepth = 64;

/// Writes `content` to `path` through a temporary file created exclusively
/// beside it (an unpredictable name, never a link followed) and a rename,
/// so readers see either the old file or the whole new one. On failure
/// (a full disk) the temporary file is removed and an output error thrown.
/// For files inside RatVision's own folders; a user-named `--out FILE` goes
/// through OutputFile (common/output_folder.h).
void writeFileAtomic(const std::filesystem::path& path, const std::string& content);

/// Reads a whole regular file of at most `max_bytes`. Throws an error of
/// `kind` naming the file when it is missing, unreadable, a directory, not a
/// regular file (a FIFO or a device: refused before any read, so nothing
/// blocks) or larger than `max_bytes`.
std::string readFileBounded(const std::filesystem::path& path, std::uintmax_t max_bytes, ErrorKind kind);

/// Throws an error of `kind` naming `path` unless it is a regular file (or a
/// link to one): missing, a directory, a FIFO or a device. For files a
/// library opens itself (zip, MATLAB); readFileBounded checks on its own.
void requireRegularFile(const std::filesystem::path& path, ErrorKind kind);

/// Reads a whole text file (at most kMaxTextBytes, a regular file); throws
/// an input error naming the file.
std::string readTextFile(const std::filesystem::path& path);

/// Parses JSON text with the rules of every JSON the tool reads: nesting at
/// most kMaxJsonDepth levels (refused while parsing), no key twice in one
/// object, numbers in range (1e999 is an error). Throws an error of `kind`
/// starting with `where` (a file, or "file:line").
nlohmann::json parseJson(const std::string& text, const std::string& where, ErrorKind kind);

/// Reads and parses a JSON file (readFileBounded at kMaxConfigBytes, then
/// parseJson). `kind` is the error's kind: a config file by default,
/// ErrorKind::kInput for a file the tool reads as input (results.json).
nlohmann::json readJsonFile(const std::filesystem::path& path, ErrorKind kind = ErrorKind::kConfig);

/// A temporary file beside `target`: `.ratvision-tmp-<pid>-<hex>-<name>`,
/// created with O_EXCL (so never through a link) and opened for writing.
/// Returns the descriptor and sets `tmp`; an output error when it cannot be
/// made.
int createTempFileBeside(const std::filesystem::path& target, std::filesystem::path& tmp);

/// `bytes` random bytes as hex (std::random_device), for names and ids.
std::string randomHex(int bytes);

/// Writes all of `content` to `fd`; false on a short write (errno set).
bool writeAll(int fd, const std::string& content);

}  // namespace ratvision
