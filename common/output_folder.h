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
  /// RatVision run folder even with `force`, or a location where the
  /// temporary folder cannot be made. `command` goes into the marker.
  OutputFolder(const std::filesystem::path& target, bool force, const std::string& command);
  /// A new folder `parent/stem`, `parent/stem-2`, ... reserved at once (an
  /// empty folder), so two runs started in the same second get two names.
  static OutputFolder unique(const std::filesystem::path& parent, const std::string& stem,
                             const std::string& command);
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
  void makeParents();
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
