#include "apps/progress.h"

#include "apps/console.h"

#include <cstdio>
#include <unistd.h>

namespace ratvision::apps {
using Clock = std::chrono::steady_clock;

Progress::Progress(bool quiet)
    : quiet_(quiet), tty_(::isatty(::fileno(userErr())) != 0), last_print_(Clock::now()) {}

void Progress::update(const std::string& stage, size_t done, size_t total) {
  if (quiet_) return;
  const auto now = Clock::now();
  if (stage != stage_) {
    if (line_open_) std::fputc('\n', userErr());
    line_open_ = false;
    stage_ = stage;
    stage_start_ = now;
    if (tty_) last_print_ = now - std::chrono::hours(1);
  }
  // A terminal redraws its bar often; a log gets a line every few seconds.
  const double since = std::chrono::duration<double>(now - last_print_).count();
  if (since < (tty_ ? 0.1 : 2.0)) return;
  last_print_ = now;
  const double elapsed = std::chrono::duration<double>(now - stage_start_).count();
  const double rate = elapsed > 0 ? static_cast<double>(done) / elapsed : 0.0;
  const double eta = rate > 0 ? static_cast<double>(total - done) / rate : 0.0;
  if (tty_) {
    const int width = 30;
    const int filled = total ? static_cast<int>(width * done / total) : width;
    std::fprintf(userErr(), "\r%-36s [%-*s] %zu/%zu %.0f/s ETA %.0fs ", stage.c_str(), width,
                 std::string(static_cast<size_t>(filled), '#').c_str(), done, total, rate, eta);
    line_open_ = true;
  } else {
    std::fprintf(userErr(), "%s: %zu/%zu (%.0f/s, ETA %.0fs)\n", stage.c_str(), done, total, rate, eta);
  }
  std::fflush(userErr());
}

void Progress::finish() {
  if (!quiet_ && line_open_) std::fputc('\n', userErr());
  line_open_ = false;
}

}  // namespace ratvision::apps
