// Placeholder until the descriptor lands.
#include "common/error.h"
#include "descriptors/factories.h"

namespace ratvision::descriptors {

std::unique_ptr<Descriptor> createOrb(const Json& /*options*/) {
  throwConfig("descriptor 'orb' is not implemented yet");
}

}  // namespace ratvision::descriptors
