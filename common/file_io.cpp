#include "common/file_io.h"

#include <fstream>
#include <sstream>

#include "common/error.h"

namespace ratvision {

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
}

std::string readTextFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throwInput(path.string() + ": cannot open file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

nlohmann::json readJsonFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throwConfig(path.string() + ": cannot open file");
  std::ostringstream ss;
  ss << in.rdbuf();
  try {
    return nlohmann::json::parse(ss.str());
  } catch (const nlohmann::json::parse_error& e) {
    throwConfig(path.string() + ": invalid JSON: " + e.what());
  }
}

}  // namespace ratvision
