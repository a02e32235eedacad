#include "common/output_folder.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <random>

#include <nlohmann/json.hpp>

#include "common/error.h"
#include "common/fault_injection.h"
#include "common/file_io.h"

namespace ratvision {
namespace fs = std::filesystem;
namespace {

std::string lastError() { return std::strerror(errno); }

// Whether `a` is `b` or one of its ancestors (both absolute and normal).
bool isAncestorOrSelf(const fs::path& a, const fs::path& b) {
  auto bi = b.begin();
  for (auto ai = a.begin(); ai != a.end(); ++ai, ++bi) {
    if (ai->empty()) continue;  // a trailing separator
    if (bi == b.end() || *ai != *bi) return false;
  }
  return true;
}

// Absolute, lexically normal, no trailing separator, symbolic links in the
// parent resolved (the last component is kept: it must not be a link).
fs::path normalise(const fs::path& p) {
  if (p.empty()) throwOutput("'': the output name is empty");
  fs::path a = fs::absolute(p).lexically_normal();
  while (!a.has_filename() && a != a.root_path()) a = a.parent_path();
  const fs::path name = a.filename();
  if (a == a.root_path() || name.empty() || name == "." || name == "..") {
    throwOutput(p.string() + ": refusing to write into the root folder");
  }
  std::error_code ec;
  const fs::path parent = fs::weakly_canonical(a.parent_path(), ec);
  if (ec) throwOutput(a.parent_path().string() + ": cannot resolve the output location: " + ec.message());
  return parent / name;
}

// `.`, `..`, `/`, the home folder and every ancestor of the current folder.
void refuseDangerous(const fs::path& given, const fs::path& target) {
  std::error_code ec;
  const fs::path cwd = fs::weakly_canonical(fs::current_path(ec), ec);
  if (!ec && isAncestorOrSelf(target, cwd)) {
    throwOutput(given.string() + ": refusing to write into the current folder or one that contains it (" +
                target.string() + ")");
  }
  if (const char* home = std::getenv("HOME"); home && *home) {
    const fs::path h = fs::weakly_canonical(home, ec);
    if (!ec && h == target) throwOutput(given.string() + ": refusing to write into the home folder");
  }
}

// Makes the missing parents of `target` from the top down, appending each to
// `made`; an output error when the parent is not a folder.
void makeParents(const fs::path& target, std::vector<fs::path>& made) {
  std::vector<fs::path> missing;
  std::error_code ec;
  for (fs::path p = target.parent_path(); !fs::exists(fs::symlink_status(p, ec)); p = p.parent_path()) {
    missing.push_back(p);
    if (p == p.root_path()) break;
  }
  for (auto it = missing.rbegin(); it != missing.rend(); ++it) {
    if (::mkdir(it->c_str(), 0777) != 0) throwOutput(it->string() + ": cannot create folder: " + lastError());
    made.push_back(*it);
    fileOperationDone();
  }
  const fs::path parent = target.parent_path();
  if (!fs::is_directory(parent, ec)) throwOutput(parent.string() + ": is not a folder");
}

// Removes the parents makeParents made, when still empty.
void removeParents(const std::vector<fs::path>& made) noexcept {
  for (auto it = made.rbegin(); it != made.rend(); ++it) ::rmdir(it->c_str());
}

void refuseLongName(const fs::path& target) {
  const long name_max = ::pathconf(target.parent_path().c_str(), _PC_NAME_MAX);
  if (name_max > 0 && target.filename().string().size() > static_cast<size_t>(name_max)) {
    throwOutput(abbreviate(target.string()) + ": the name is longer than " + std::to_string(name_max) + " bytes");
  }
}

bool isEmptyFolder(const fs::path& dir) {
  std::error_code ec;
  fs::directory_iterator it(dir, ec);
  return !ec && it == fs::directory_iterator();
}

// The parent folder's lock, held while a commit checks and swaps.
class ParentLock {
 public:
  explicit ParentLock(const fs::path& parent) : fd_(::open(parent.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC)) {
    if (fd_ < 0) throwOutput(parent.string() + ": cannot open the folder: " + lastError());
    if (::flock(fd_, LOCK_EX) != 0) {
      ::close(fd_);
      throwOutput(parent.string() + ": cannot lock the folder: " + lastError());
    }
  }
  ~ParentLock() { ::close(fd_); }
  ParentLock(const ParentLock&) = delete;
  ParentLock& operator=(const ParentLock&) = delete;

 private:
  int fd_;
};

int swapFolders(const fs::path& a, const fs::path& b) {
  return ::renameat2(AT_FDCWD, a.c_str(), AT_FDCWD, b.c_str(), RENAME_EXCHANGE);
}

[[noreturn]] void throwChanged(const fs::path& target) {
  throwOutput(target.string() + ": changed while this run was writing (another run?); it was left as it is");
}

}  // namespace

namespace {
// A string field of the marker of `dir`, "" when there is no valid marker.
std::string markerField(const fs::path& dir, const char* key) {
  const fs::path marker = dir / kRunMarker;
  std::error_code ec;
  if (!fs::is_regular_file(fs::symlink_status(marker, ec)) || fs::file_size(marker, ec) > 4096) return "";
  std::ifstream in(marker);
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object() || !j.contains("id") || !j["id"].is_string()) return "";
  return j.contains(key) && j[key].is_string() ? j[key].get<std::string>() : "";
}
}  // namespace

std::string runFolderId(const fs::path& dir) { return markerField(dir, "id"); }

std::string runFolderCommand(const fs::path& dir) { return markerField(dir, "command"); }

size_t removeStaleTempFolders(const fs::path& parent) {
  std::error_code ec;
  size_t removed = 0;
  const std::string prefix = kTempPrefix;
  for (fs::directory_iterator it(parent, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    const long pid = std::strtol(name.c_str() + prefix.size(), nullptr, 10);
    if (pid <= 0 || pid > INT_MAX) continue;
    if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;  // still running
    std::error_code e2;
    if (!fs::is_directory(fs::symlink_status(it->path(), e2))) continue;
    if (runFolderId(it->path()).empty() && !isEmptyFolder(it->path())) continue;
    fs::remove_all(it->path(), e2);
    if (!e2) ++removed;
  }
  return removed;
}

OutputFolder::OutputFolder(const fs::path& target, bool force, const std::string& command,
                           const std::vector<fs::path>& inputs) {
  target_ = normalise(target);
  refuseDangerous(target, target_);
  refuseInputOverlap(target_, inputs);
  try {
    makeParents(target_, made_parents_);
    inspectTarget(force);
    makeTemp(command);
  } catch (...) {
    discard();
    throw;
  }
}

OutputFolder OutputFolder::unique(const fs::path& parent, const std::string& stem, const std::string& command,
                                  const std::vector<fs::path>& inputs) {
  OutputFolder f;
  f.target_ = normalise(parent / stem);
  refuseDangerous(parent / stem, f.target_);
  try {
    makeParents(f.target_, f.made_parents_);
    const fs::path base = f.target_;
    for (int i = 1;; ++i) {
      f.target_ = i == 1 ? base : fs::path(base.string() + "-" + std::to_string(i));
      refuseInputOverlap(f.target_, inputs);
      if (::mkdir(f.target_.c_str(), 0777) == 0) break;
      if (errno != EEXIST || i == 1000) throwOutput(f.target_.string() + ": cannot create folder: " + lastError());
    }
    f.reserved_ = true;
    fileOperationDone();
    f.inspectTarget(false);
    f.makeTemp(command);
  } catch (...) {
    f.discard();
    throw;
  }
  return f;
}

OutputFolder::OutputFolder(OutputFolder&& o) noexcept
    : target_(std::move(o.target_)),
      tmp_(std::move(o.tmp_)),
      state_(o.state_),
      dev_(o.dev_),
      ino_(o.ino_),
      old_id_(std::move(o.old_id_)),
      reserved_(o.reserved_),
      made_parents_(std::move(o.made_parents_)),
      done_(o.done_) {
  o.done_ = true;
}

OutputFolder::~OutputFolder() { discard(); }

void OutputFolder::inspectTarget(bool force) {
  refuseLongName(target_);
  struct stat st {};
  if (::lstat(target_.c_str(), &st) != 0) {
    if (errno != ENOENT) throwOutput(target_.string() + ": cannot read: " + lastError());
    state_ = State::kAbsent;
    return;
  }
  if (S_ISLNK(st.st_mode)) throwOutput(target_.string() + ": is a symbolic link; give the folder itself");
  if (!S_ISDIR(st.st_mode)) throwOutput(target_.string() + ": exists and is not a folder");
  if (isEmptyFolder(target_)) {
    state_ = State::kEmpty;
    dev_ = st.st_dev;
    ino_ = st.st_ino;
    return;
  }
  if (!force) {
    throwOutput(target_.string() + ": output folder exists and is not empty (use --force to replace a RatVision run folder)");
  }
  old_id_ = runFolderId(target_);
  if (old_id_.empty()) {
    throwOutput(target_.string() + ": is not a RatVision run folder (no " + kRunMarker +
                " marker); refusing to replace it even with --force");
  }
  state_ = State::kRunFolder;
}

void OutputFolder::makeTemp(const std::string& command) {
  const fs::path parent = target_.parent_path();
  removeStaleTempFolders(parent);
  tmp_ = parent / (std::string(kTempPrefix) + std::to_string(::getpid()) + "-" + randomHex(4));
  if (::mkdir(tmp_.c_str(), 0777) != 0) {
    const std::string why = lastError();
    tmp_.clear();
    throwOutput(parent.string() + ": cannot create the output folder here: " + why);
  }
  fileOperationDone();
  const nlohmann::json marker = {{"id", randomHex(8)},
                                 {"command", command},
                                 {"pid", ::getpid()},
                                 {"created", static_cast<long long>(std::time(nullptr))}};
  writeFileAtomic(tmp_ / kRunMarker, marker.dump() + "\n");
}

void OutputFolder::commit() {
  if (done_) throwOutput(target_.string() + ": committed twice");
  const ParentLock lock(target_.parent_path());
  switch (state_) {
    case State::kAbsent:
      if (::renameat2(AT_FDCWD, tmp_.c_str(), AT_FDCWD, target_.c_str(), RENAME_NOREPLACE) != 0) {
        if (errno == EEXIST) throwChanged(target_);
        throwOutput(target_.string() + ": cannot move the folder into place: " + lastError());
      }
      fileOperationDone();
      break;
    case State::kEmpty: {
      struct stat st {};
      if (::lstat(target_.c_str(), &st) != 0 || !S_ISDIR(st.st_mode) || st.st_dev != dev_ || st.st_ino != ino_ ||
          !isEmptyFolder(target_)) {
        throwChanged(target_);
      }
      if (swapFolders(tmp_, target_) != 0) throwOutput(target_.string() + ": cannot move the folder into place: " + lastError());
      fileOperationDone();
      if (::rmdir(tmp_.c_str()) != 0) {  // someone wrote into the empty folder: give it back
        swapFolders(tmp_, target_);
        throwChanged(target_);
      }
      fileOperationDone();
      break;
    }
    case State::kRunFolder: {
      if (runFolderId(target_) != old_id_) throwChanged(target_);
      if (swapFolders(tmp_, target_) != 0) throwOutput(target_.string() + ": cannot move the folder into place: " + lastError());
      fileOperationDone();
      // The old run folder now has the temporary name: its results.json
      // goes first, so a kill here leaves no complete-looking leftover.
      std::error_code ec;
      fs::remove(tmp_ / "results.json", ec);
      fileOperationDone();
      fs::remove_all(tmp_, ec);  // a failure leaves a stale temporary folder, removed by the next run
      fileOperationDone();
      break;
    }
  }
  done_ = true;
}

void OutputFolder::discard() noexcept {
  if (done_) return;
  done_ = true;
  std::error_code ec;
  if (!tmp_.empty()) fs::remove_all(tmp_, ec);
  if (reserved_) {
    struct stat st {};
    if (::lstat(target_.c_str(), &st) == 0 && S_ISDIR(st.st_mode) && st.st_ino == ino_ && st.st_dev == dev_) {
      ::rmdir(target_.c_str());  // only when still empty
    }
  }
  removeParents(made_parents_);
}

void refuseInputOverlap(const fs::path& target, const std::vector<fs::path>& inputs) {
  std::error_code ec;
  const fs::path t = fs::weakly_canonical(fs::absolute(target, ec), ec);
  if (ec) return;  // an unresolvable target fails where it is made
  for (const fs::path& input : inputs) {
    if (input.empty()) continue;
    std::error_code e2;
    const fs::path in = fs::canonical(input, e2);
    if (e2) continue;  // not there: nothing to overwrite
    if (t == in) throwOutput(target.string() + ": is an input of this run (" + input.string() + "); write elsewhere");
    if (isAncestorOrSelf(t, in))
      throwOutput(target.string() + ": holds an input of this run (" + input.string() + "); write elsewhere");
    if (isAncestorOrSelf(in, t))
      throwOutput(target.string() + ": lies inside an input folder of this run (" + input.string() + "); write elsewhere");
  }
}

namespace {

std::string fnv1a64(const std::string& bytes) {
  uint64_t h = 1469598103934665603ULL;
  for (const char c : bytes) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ULL;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

bool isRegularNotLink(const fs::path& p, struct stat& st) { return ::lstat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode); }

}  // namespace

fs::path sidecarOf(const fs::path& file) {
  std::string name = ".";
  name += file.filename().string();
  name += ".ratvision";
  return file.parent_path() / name;
}

bool isOurOutputFile(const fs::path& file) {
  struct stat st {}, side {};
  const fs::path sidecar = sidecarOf(file);
  if (!isRegularNotLink(file, st) || !isRegularNotLink(sidecar, side) || side.st_size > 4096) return false;
  try {
    const nlohmann::json j = parseJson(readFileBounded(sidecar, 4096, ErrorKind::kOutput), sidecar.string(), ErrorKind::kOutput);
    if (!j.is_object() || !j.contains("bytes") || !j["bytes"].is_number_unsigned() || !j.contains("fnv1a64") ||
        !j["fnv1a64"].is_string() || j["bytes"].get<uint64_t>() != static_cast<uint64_t>(st.st_size)) {
      return false;
    }
    return fnv1a64(readFileBounded(file, kMaxTextBytes, ErrorKind::kOutput)) == j["fnv1a64"].get<std::string>();
  } catch (const Error&) {
    return false;
  }
}

OutputFile::OutputFile(const fs::path& target, bool force, const std::string& command,
                       const std::vector<fs::path>& inputs)
    : command_(command) {
  target_ = normalise(target);
  refuseInputOverlap(target_, inputs);
  refuseLongName(target_);
  try {
    makeParents(target_, made_parents_);
    struct stat st {};
    if (::lstat(target_.c_str(), &st) == 0) {
      if (S_ISLNK(st.st_mode)) throwOutput(target_.string() + ": is a symbolic link; refusing to write through it");
      if (S_ISDIR(st.st_mode)) throwOutput(target_.string() + ": is a folder; --out names the " + command + " file");
      if (!S_ISREG(st.st_mode))
        throwOutput(target_.string() + ": is not a regular file (a device, pipe or socket); refusing to replace it");
      if (!force) throwOutput(target_.string() + ": exists; --force replaces a file RatVision wrote");
      if (!isOurOutputFile(target_)) {
        throwOutput(target_.string() + ": was not written by RatVision, or was changed since (no matching " +
                    sidecarOf(target_).filename().string() + "); refusing to replace it even with --force");
      }
      replace_ = true;
    } else if (errno != ENOENT) {
      throwOutput(target_.string() + ": cannot read: " + lastError());
    }
    fd_ = createTempFileBeside(target_, tmp_);
    fileOperationDone();
  } catch (...) {
    discard();
    throw;
  }
}

OutputFile::~OutputFile() { discard(); }

void OutputFile::commit(const std::string& content) {
  if (done_) throwOutput(target_.string() + ": committed twice");
  const auto fail = [&](const std::string& what) {
    const std::string why = lastError();
    throwOutput(target_.string() + ": " + what + ": " + why);
  };
  const bool written = writeAll(fd_, content);
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0 || !written) fail("write failed");
  fileOperationDone();
  {
    const ParentLock lock(target_.parent_path());
    if (replace_) {
      if (!isOurOutputFile(target_)) throwChanged(target_);
      if (::rename(tmp_.c_str(), target_.c_str()) != 0) fail("cannot move the file into place");
    } else if (::renameat2(AT_FDCWD, tmp_.c_str(), AT_FDCWD, target_.c_str(), RENAME_NOREPLACE) != 0) {
      if (errno == EEXIST) throwChanged(target_);
      fail("cannot move the file into place");
    }
    tmp_.clear();
    fileOperationDone();
  }
  done_ = true;
  const nlohmann::json sidecar = {{"written_by", "ratvision " + command_},
                                  {"bytes", content.size()},
                                  {"fnv1a64", fnv1a64(content)}};
  writeFileAtomic(sidecarOf(target_), sidecar.dump() + "\n");
}

void OutputFile::discard() noexcept {
  if (done_) return;
  done_ = true;
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  if (!tmp_.empty()) ::unlink(tmp_.c_str());
  removeParents(made_parents_);
}

}  // namespace ratvision
