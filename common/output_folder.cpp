#include "common/output_folder.h"

#include <unistd.h>

#include "common/error.h"

namespace ratvision {

void checkOutputFolder(const std::filesystem::path& out, bool force) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(out, ec)) return;
  if (!fs::is_directory(out, ec)) throwOutput(out.string() + ": exists and is not a folder");
  if (!fs::is_empty(out, ec) && !force) {
    throwOutput(out.string() + ": output folder exists and is not empty (use --force to replace it)");
  }
}

void writeFolderAtomically(const std::filesystem::path& out, bool force,
                           const std::function<void(const std::filesystem::path& tmp)>& fill) {
  namespace fs = std::filesystem;
  checkOutputFolder(out, force);
  const fs::path parent = out.has_parent_path() ? out.parent_path() : fs::path(".");
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec) throwOutput(parent.string() + ": cannot create folder: " + ec.message());
  std::string name = ".";  // built step by step: GCC 12 warns falsely (-Wrestrict) on "." + s
  name += out.filename().string();
  name += ".partial-";
  name += std::to_string(::getpid());
  const fs::path tmp = parent / name;
  fs::remove_all(tmp, ec);
  if (!fs::create_directory(tmp, ec)) throwOutput(tmp.string() + ": cannot create folder: " + ec.message());
  try {
    fill(tmp);
    if (fs::exists(out)) fs::remove_all(out);
    fs::rename(tmp, out, ec);
    if (ec) throwOutput(out.string() + ": cannot move the folder into place: " + ec.message());
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
  }
}

}  // namespace ratvision
