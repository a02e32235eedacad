#pragma once

// Run folders written safely. The tool deletes only what it made: a folder
// is replaced only when it is empty or carries the marker file that this
// class writes into every folder it makes, and the replacement is atomic
// (renameat2 RENAME_EXCHANGE), so at every instant `--out` holds either the
// old complete folder or the new complete one.

#include <sys/types.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace ratvision {

/// Name of the marker file in every folder RatVision writes.
inline constexpr const char* kRunMarker = ".ratvision-run";
/// Prefix of temporary folders: `.ratvision-tmp-<pid>-<hex>` beside the target.
inline constexpr const char* kTempPrefix = ".ratvision-tmp-";

/// An output folder being written. The constructor checks the target and
/// creates the temporary folder beside it, so an unwritable location fails
/// before any work; fill path(), then commit(). Without commit() the
/// destructor removes the temporary folder and any parent folders it made.
class OutputFolder {
 public:
  /// Throws an output error when `target` is refused: `/`, the home folder,
  /// the current folder or one of its ancestors, a symbolic link, a file, a
  /// non-empty folder without `force`, a non-empty folder that is not a
  /// RatVision run folder even with `force`, one of the run's `inputs` or a
  /// folder that holds or lies inside one (see refuseInputOverlap), or a
  /// location where the temporary folder cannot be made. `command` goes
  /// into the marker.
  OutputFolder(const std::filesystem::path& target, bool force, const std::string& command,
               const std::vector<std::filesystem::path>& inputs);
  /// A new folder `parent/stem`, `parent/stem-2`, ... reserved at once (an
  /// empty folder), so two runs started in the same second get two names.
  static OutputFolder unique(const std::filesystem::path& parent, const std::string& stem,
                             const std::string& command, const std::vector<std::filesystem::path>& inputs);
  ~OutputFolder();
  OutputFolder(OutputFolder&& other) noexcept;
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;
  OutputFolder& operator=(OutputFolder&&) = delete;

  /// The temporary folder to fill.
  const std::filesystem::path& path() const { return tmp_; }
  /// The normalised target (absolute, no trailing slash).
  const std::filesystem::path& target() const { return target_; }
  /// Moves the filled folder into place. Throws an output error, leaving
  /// whatever is at the target untouched, when the target changed since the
  /// constructor looked at it (another run wrote it).
  void commit();

 private:
  enum class State { kAbsent, kEmpty, kRunFolder };
  OutputFolder() = default;
  void inspectTarget(bool force);
  void makeTemp(const std::string& command);
  void discard() noexcept;

  std::filesystem::path target_, tmp_;
  State state_ = State::kAbsent;
  dev_t dev_ = 0;                 // kEmpty: the folder seen at the start
  ino_t ino_ = 0;
  std::string old_id_;            // kRunFolder: the marker id of the folder to replace
  bool reserved_ = false;         // unique(): the empty target is ours to remove on failure
  std::vector<std::filesystem::path> made_parents_;  // made here, removed on failure if empty
  bool done_ = false;
};

/// A user-named output file (`table --out F`, `report --out F`) being
/// written. The constructor checks F and creates an exclusive temporary file
/// beside it, so output problems fail before any work; commit() writes the
/// content and moves it into place. Without commit() the destructor removes
/// the temporary file and any parent folders it made.
///
/// F is refused (output error) when it is a folder, a symbolic link or any
/// other non-regular file, one of `inputs` or inside one; when it exists,
/// without `force`; and with `force` unless RatVision wrote it and it is
/// unchanged since: every written F has a sidecar `.F.ratvision` (JSON:
/// command, size, FNV-1a hash of the bytes) and only a file whose bytes
/// still match its sidecar is replaced. Without `force` the move is
/// exclusive (renameat2 RENAME_NOREPLACE): of two runs to one F, one wins
/// and the other fails with an output error.
class OutputFile {
 public:
  OutputFile(const std::filesystem::path& target, bool force, const std::string& command,
             const std::vector<std::filesystem::path>& inputs);
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  const std::filesystem::path& target() const { return target_; }
  /// Writes `content` and moves it into place (then the sidecar).
  void commit(const std::string& content);

 private:
  void discard() noexcept;

  std::filesystem::path target_, tmp_;
  std::string command_;
  int fd_ = -1;
  bool replace_ = false;  // force and F is ours: rename over it
  std::vector<std::filesystem::path> made_parents_;
  bool done_ = false;
};

/// The sidecar of a file written by OutputFile: `.NAME.ratvision` beside it.
std::filesystem::path sidecarOf(const std::filesystem::path& file);
/// Whether `file` is a regular file that OutputFile wrote, unchanged since.
bool isOurOutputFile(const std::filesystem::path& file);

/// Throws an output error when writing `target` would write over or into an
/// input: `target` is an input, an input lies inside `target` (it would be
/// replaced), or `target` lies inside an input folder. Paths are compared
/// after resolving symbolic links; inputs that do not exist are ignored.
void refuseInputOverlap(const std::filesystem::path& target, const std::vector<std::filesystem::path>& inputs);

/// The marker id of a RatVision run folder, or "" when `dir` has no marker.
std::string runFolderId(const std::filesystem::path& dir);
/// The command that wrote a RatVision run folder ("bench", "slam", ...), as
/// its marker says, or "" when `dir` has no marker.
std::string runFolderCommand(const std::filesystem::path& dir);

/// Removes temporary folders `.ratvision-tmp-<pid>-*` in `parent` whose
/// process no longer runs and that hold a marker or nothing. Returns how
/// many were removed.
size_t removeStaleTempFolders(const std::filesystem::path& parent);

}  // namespace ratvision
