// Placeholder until the descriptor lands.
#include "common/error.h"
#include "descriptors/factories.h"

namespace ratvision::descriptors {

std::unique_ptr<Descriptor> createGaborGrid(const Json& /*options*/) {
  throwConfig("descriptor 'gabor_grid' is not implemented yet");
}

}  // namespace ratvision::descriptors
