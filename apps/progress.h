#pragma once

#include <chrono>
#include <string>

namespace ratvision::apps {

/// Progress on stderr: a bar with items/s and ETA on a terminal, a plain
/// line every few seconds otherwise, nothing when quiet.
class Progress {
 public:
  explicit Progress(bool quiet);
  void update(const std::string& stage, size_t done, size_t total);
  void finish();

 private:
  bool quiet_;
  bool tty_;
  std::string stage_;
  std::chrono::steady_clock::time_point stage_start_, last_print_;
  bool line_open_ = false;
};

}  // namespace ratvision::apps
