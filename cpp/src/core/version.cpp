#include "hmmotion/core/version.hpp"

namespace hmmotion {
const char* version() { return HMMOTION_VERSION; }
}  // namespace hmmotion
