#pragma once

namespace hmmotion {
/// The library version, e.g. "0.1.0".
const char* version();
}  // namespace hmmotion
