#include "descriptors/descriptor.h"

#include "common/error.h"
#include "descriptors/intensity_profile.h"

namespace ratvision::descriptors {

std::vector<std::string> Descriptor::names() { return {"intensity_profile"}; }

std::unique_ptr<Descriptor> Descriptor::create(const std::string& name, const Json& options) {
  if (name == "intensity_profile") {
    return std::make_unique<IntensityProfile>(
        optionsFromJson<IntensityProfileOptions>(options, name));
  }
  std::string list;
  for (const auto& n : names()) list += (list.empty() ? "" : ", ") + n;
  throwConfig("unknown descriptor '" + name + "'; valid descriptors: " + list);
}

}  // namespace ratvision::descriptors
