#include "common/file_io.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <random>
#include <set>
#include <vector>

#include "common/error.h"
#include "common/fault_injection.h"

namespace ratvision {
namespace {

std::string lastError() { return std::strerror(errno); }

// Closes a descriptor when it goes out of scope.
struct FdCloser {
  int fd;
  ~FdCloser() {
    if (fd >= 0) ::close(fd);
  }
};

}  // namespace

std::string randomHex(int bytes) {
  std::random_device rd;
  std::string s;
  char buf[3];
  for (int i = 0; i < bytes; ++i) {
    std::snprintf(buf, sizeof buf, "%02x", static_cast<unsigned>(rd() & 0xff));
    s += buf;
  }
  return s;
}

bool writeAll(int fd, const std::string& content) {
  size_t done = 0;
  while (done < content.size()) {
    const ssize_t n = ::write(fd, content.data() + done, content.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    if (n == 0) {
      errno = ENOSPC;
      return false;
    }
    done += static_cast<size_t>(n);
  }
  return true;
}

int createTempFileBeside(const std::filesystem::path& target, std::filesystem::path& tmp) {
  const std::filesystem::path parent = target.has_parent_path() ? target.parent_path() : std::filesystem::path(".");
  // Short enough for NAME_MAX whatever the target's name is.
  const std::string name = target.filename().string().substr(0, 100);
  for (int attempt = 0; attempt < 100; ++attempt) {
    tmp = parent / (".ratvision-tmp-" + std::to_string(::getpid()) + "-" + randomHex(8) + "-" + name);
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
    if (fd >= 0) return fd;
    if (errno != EEXIST) {
      const std::string why = lastError();
      tmp.clear();
      throwOutput(target.string() + ": cannot create a temporary file beside it: " + why);
    }
  }
  tmp.clear();
  throwOutput(target.string() + ": cannot create a temporary file beside it (100 names taken)");
}

void writeFileAtomic(const std::filesystem::path& path, const std::string& content) {
  if (path.empty() || !path.has_filename()) throwOutput("the output file name is empty (" + path.string() + ")");
  std::filesystem::path tmp;
  const int fd = createTempFileBeside(path, tmp);
  const auto fail = [&](const std::string& what) {
    const std::string why = lastError();
    ::unlink(tmp.c_str());
    throwOutput(path.string() + ": " + what + ": " + why);
  };
  if (!writeAll(fd, content)) {
    ::close(fd);
    fail("write failed");
  }
  if (::close(fd) != 0) fail("write failed");
  if (::rename(tmp.c_str(), path.c_str()) != 0) fail("cannot move the written file into place");
  fileOperationDone();
}

std::string readFileBounded(const std::filesystem::path& path, std::uintmax_t max_bytes, ErrorKind kind) {
  // O_NONBLOCK: opening a FIFO without a writer must not wait; the file's
  // type is checked on the open descriptor before any read.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    if (errno == ENOENT) throw Error(kind, path.string() + ": no such file");
    throw Error(kind, path.string() + ": cannot open file: " + lastError());
  }
  const FdCloser closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) throw Error(kind, path.string() + ": cannot read: " + lastError());
  if (S_ISDIR(st.st_mode)) throw Error(kind, path.string() + ": is a directory");
  if (!S_ISREG(st.st_mode)) throw Error(kind, path.string() + ": is not a regular file (a pipe or a device)");
  const auto size = static_cast<std::uintmax_t>(st.st_size);
  if (size > max_bytes) {
    throw Error(kind, path.string() + ": " + std::to_string(size) + " bytes exceed the limit of " +
                          std::to_string(max_bytes) + " bytes");
  }
  std::string text(static_cast<size_t>(size), '\0');
  size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::read(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw Error(kind, path.string() + ": read failed: " + lastError());
    if (n == 0) break;  // shrank while reading
    done += static_cast<size_t>(n);
  }
  text.resize(done);
  return text;
}

void requireRegularFile(const std::filesystem::path& path, ErrorKind kind) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    if (errno == ENOENT) throw Error(kind, path.string() + ": no such file");
    throw Error(kind, path.string() + ": cannot read: " + lastError());
  }
  if (S_ISDIR(st.st_mode)) throw Error(kind, path.string() + ": is a directory");
  if (!S_ISREG(st.st_mode)) throw Error(kind, path.string() + ": is not a regular file (a pipe or a device)");
}

std::string readTextFile(const std::filesystem::path& path) {
  return readFileBounded(path, kMaxTextBytes, ErrorKind::kInput);
}

nlohmann::json parseJson(const std::string& text, const std::string& where, ErrorKind kind) {
  // nlohmann's parser is iterative, but copying and dumping a value recurse:
  // refusing deep nesting here keeps every later step safe. `depth` counts
  // the enclosing containers, so the outermost '[' or '{' is at depth 0.
  // The keys seen so far in each open object find a key given twice.
  std::vector<std::set<std::string>> keys;
  auto check = [&](int depth, nlohmann::json::parse_event_t event, nlohmann::json& value) {
    using E = nlohmann::json::parse_event_t;
    if ((event == E::array_start || event == E::object_start) && depth >= kMaxJsonDepth) {
      throw Error(kind, where + ": JSON nested deeper than " + std::to_string(kMaxJsonDepth) + " levels");
    }
    if (event == E::object_start) keys.emplace_back();
    if (event == E::object_end && !keys.empty()) keys.pop_back();
    if (event == E::key && !keys.empty() && !keys.back().insert(value.get<std::string>()).second) {
      throw Error(kind, where + ": key '" + abbreviate(value.get<std::string>()) + "' given twice in one object");
    }
    return true;
  };
  try {
    return nlohmann::json::parse(text, check);
  } catch (const nlohmann::json::exception& e) {
    // parse_error and out_of_range (a number such as 1e999) alike; the text
    // ends with the token read, which can be long.
    throw Error(kind, where + ": invalid JSON: " + abbreviate(e.what(), 200));
  }
}

nlohmann::json readJsonFile(const std::filesystem::path& path, ErrorKind kind) {
  return parseJson(readFileBounded(path, kMaxConfigBytes, kind), path.string(), kind);
}

}  // namespace ratvision
