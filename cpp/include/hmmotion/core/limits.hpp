// The library's memory limit: every size that comes from a user (frame counts, state counts, durations, sample
// counts) is checked against it before anything is allocated, with an InvalidArgument naming the argument.
#pragma once

#include <cstdint>

#include "hmmotion/core/types.hpp"

namespace hmmotion {

/// The most bytes one call may allocate from user-given sizes. Default: the environment variable
/// HMMOTION_MAX_BYTES (a positive integer of bytes) when set, else 8 GiB. Thread-safe (an atomic).
std::uint64_t max_bytes();
/// Set the limit (>= 1); throws InvalidArgument naming "max_bytes" otherwise. Python: hmmotion.limits.
void set_max_bytes(std::uint64_t bytes);

/// Throws InvalidArgument naming `arg` unless `count` items of `bytes_per_item` bytes (plus `fixed_bytes`) fit in
/// max_bytes(); the estimate is computed in floating point so that no product overflows. `what` says what is
/// allocated (e.g. "frames of 6 doubles"). A negative count is refused too.
void check_allocation(const char* arg, double count, double bytes_per_item, const char* what, double fixed_bytes = 0.0);

/// The same as a yes/no answer (no throw).
bool allocation_fits(double count, double bytes_per_item, double fixed_bytes = 0.0);

}  // namespace hmmotion
