#include "apps/console.h"

#include <fcntl.h>
#include <unistd.h>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>

#include <opencv2/core/utils/logger.hpp>

#include "common/error.h"

namespace ratvision::apps {
namespace {
std::FILE* g_err = nullptr;

// The whole text as a finite or infinite double, nothing left over.
bool parseNumber(const std::string& text, double& v) {
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, v);
  return !text.empty() && ec == std::errc() && ptr == end;
}
}  // namespace

std::FILE* userErr() { return g_err ? g_err : stderr; }

void silenceLibraryOutput() {
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  if (const char* keep = std::getenv("RATVISION_LIBRARY_STDERR"); keep && std::string(keep) == "1") return;
  const int saved = ::dup(2);
  const int null = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
  if (saved < 0 || null < 0) return;  // keep the plain stderr
  ::fcntl(saved, F_SETFD, FD_CLOEXEC);
  std::FILE* err = ::fdopen(saved, "w");
  if (!err) return;
  std::setvbuf(err, nullptr, _IONBF, 0);
  std::fflush(stderr);
  ::dup2(null, 2);
  ::close(null);
  g_err = err;
}

CLI::Validator integerIn(long long lo, long long hi) {
  const std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  return CLI::Validator(
      [lo, hi, range](std::string& text) -> std::string {
        long long v = 0;
        const char* end = text.data() + text.size();
        const auto [ptr, ec] = std::from_chars(text.data(), end, v);
        if (text.empty() || ec != std::errc() || ptr != end || v < lo || v > hi) {
          return "'" + abbreviate(text) + "' is not an integer in " + range;
        }
        return "";
      },
      "INT in " + range);
}

CLI::Validator unsignedInteger64() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        uint64_t v = 0;
        const char* end = text.data() + text.size();
        // from_chars takes no '+', and into an unsigned type no '-'; out of range is an error, not a wrap.
        const auto [ptr, ec] = std::from_chars(text.data(), end, v);
        if (text.empty() || ec != std::errc() || ptr != end) {
          return "'" + abbreviate(text) + "' is not an integer in [0, 18446744073709551615]";
        }
        return "";
      },
      "UINT64");
}

CLI::Validator positiveNumber(double hi) {
  char limit[32];
  std::snprintf(limit, sizeof limit, "%g", hi);
  return CLI::Validator(
      [hi, bound = std::string(limit)](std::string& text) -> std::string {
        double v = 0;
        if (!parseNumber(text, v) || !std::isfinite(v) || v <= 0 || v > hi) {
          return "'" + abbreviate(text) + "' is not a number in (0, " + bound + "]";
        }
        return "";
      },
      "NUMBER > 0");
}

CLI::Validator headingDegrees() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        double v = 0;
        const bool ok = parseNumber(text, v) && (v == -1.0 || (v >= 0 && v <= 180));
        return ok ? "" : "'" + abbreviate(text) + "' is not a heading tolerance in [0, 180] degrees or -1 (ignore)";
      },
      "DEGREES");
}

}  // namespace ratvision::apps
