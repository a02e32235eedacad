// Placeholder until the descriptor lands.
#include "common/error.h"
#include "descriptors/factories.h"

namespace ratvision::descriptors {

std::unique_ptr<Descriptor> createFtProfile(const Json& /*options*/) {
  throwConfig("descriptor 'ft_profile' is not implemented yet");
}

}  // namespace ratvision::descriptors
