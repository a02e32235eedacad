#pragma once

// One creator per descriptor, each defined beside its descriptor; the only
// place that lists them is Descriptor::create.

#include <memory>

#include "descriptors/descriptor.h"

namespace ratvision::descriptors {

std::unique_ptr<Descriptor> createIntensityProfile(const Json& options);
std::unique_ptr<Descriptor> createFtProfile(const Json& options);
std::unique_ptr<Descriptor> createGaborGrid(const Json& options);
std::unique_ptr<Descriptor> createOrb(const Json& options);

}  // namespace ratvision::descriptors
