#include "common/file_io.h"

#include <cstdint>
#include <fstream>
#include <sstream>

#include "common/error.h"
#include "common/fault_injection.h"

namespace ratvision {
namespace {

constexpr std::uintmax_t kMaxConfigBytes = 1 << 20;
constexpr int kMaxJsonDepth = 64;

// Opens a file for reading; throws an error of `kind` naming the file when
// it is missing, unreadable or a directory.
std::ifstream openForReading(const std::filesystem::path& path, ErrorKind kind) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw Error(kind, path.string() + ": is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(kind, path.string() + ": cannot open file");
  return in;
}

}  // namespace

void writeFileAtomic(const std::filesystem::path& path, const std::string& content) {
  std::filesystem::path tmp = path;
  tmp += ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throwOutput(tmp.string() + ": cannot open for writing");
    out << content;
    out.flush();
    if (!out) throwOutput(tmp.string() + ": write failed");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throwOutput(path.string() + ": cannot rename from " + tmp.string() + ": " + ec.message());
  fileOperationDone();
}

std::string readTextFile(const std::filesystem::path& path) {
  std::ifstream in = openForReading(path, ErrorKind::kInput);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

nlohmann::json readJsonFile(const std::filesystem::path& path, ErrorKind kind) {
  std::ifstream in = openForReading(path, kind);
  const std::string limit = std::to_string(kMaxConfigBytes) + " bytes (1 MB) limit of " +
                            (kind == ErrorKind::kConfig ? "config" : "result") + " files";
  // A regular file is refused by its size before reading; the bounded read
  // below also stops a pipe or device that never ends.
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (!ec && size > kMaxConfigBytes)
    throw Error(kind, path.string() + ": " + std::to_string(size) + " bytes exceed the " + limit);
  std::string text(kMaxConfigBytes + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  if (in.bad()) throw Error(kind, path.string() + ": read failed");
  text.resize(static_cast<size_t>(in.gcount()));
  if (text.size() > kMaxConfigBytes) throw Error(kind, path.string() + ": file exceeds the " + limit);

  // nlohmann's parser is iterative, but copying and dumping a value recurse:
  // refusing deep nesting here keeps every later step safe. `depth` counts
  // the enclosing containers, so the outermost '[' or '{' is at depth 0.
  auto limit_depth = [&](int depth, nlohmann::json::parse_event_t event, nlohmann::json& /*value*/) {
    if ((event == nlohmann::json::parse_event_t::array_start ||
         event == nlohmann::json::parse_event_t::object_start) &&
        depth >= kMaxJsonDepth) {
      throw Error(kind, path.string() + ": JSON nested deeper than " + std::to_string(kMaxJsonDepth) +
                  " levels");
    }
    return true;
  };
  try {
    return nlohmann::json::parse(text, limit_depth);
  } catch (const nlohmann::json::exception& e) {
    // parse_error and out_of_range (a number such as 1e999) alike; the text
    // ends with the token read, which can be long.
    throw Error(kind, path.string() + ": invalid JSON: " + abbreviate(e.what(), 200));
  }
}

}  // namespace ratvision
