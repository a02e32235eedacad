#include "slam/backend.h"

#include "slam/cuf.h"
#include "slam/pose_cells.h"

namespace ratvision::slam {

std::vector<std::string> backendNames() { return {"posecells", "cuf"}; }

std::unique_ptr<Backend> Backend::create(const std::string& name, const Json& options, const std::string& where) {
  if (name == "posecells") return std::make_unique<PoseCellNetwork>(optionsFromJson<PoseCellOptions>(options, where));
  if (name == "cuf") return std::make_unique<CausalUpdateFilter>(optionsFromJson<CufOptions>(options, where));
  std::string list;
  for (const auto& n : backendNames()) list += (list.empty() ? "" : ", ") + n;
  throwConfig(where + ": unknown back end '" + abbreviate(name) + "'; valid back ends: " + list);
}

}  // namespace ratvision::slam
