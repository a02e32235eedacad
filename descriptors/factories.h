#pragma once

// One creator per descriptor, each defined beside its descriptor; the only
// place that lists them is Descriptor::create.

#include <memory>
#include <string>

#include "descriptors/descriptor.h"

namespace ratvision::descriptors {

// `where` names the options in errors: "orb", or "my.json: orb".
std::unique_ptr<Descriptor> createIntensityProfile(const Json& options, const std::string& where);
std::unique_ptr<Descriptor> createFtProfile(const Json& options, const std::string& where);
std::unique_ptr<Descriptor> createGaborGrid(const Json& options, const std::string& where);
std::unique_ptr<Descriptor> createOrb(const Json& options, const std::string& where);

}  // namespace ratvision::descriptors
