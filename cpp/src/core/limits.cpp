#include "hmmotion/core/limits.hpp"

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "hmmotion/core/error.hpp"

namespace hmmotion {

namespace {
constexpr std::uint64_t kDefaultMaxBytes = std::uint64_t(8) << 30;  // 8 GiB

std::uint64_t initial_max_bytes() {
  const char* env = std::getenv("HMMOTION_MAX_BYTES");
  if (env == nullptr || *env == '\0') return kDefaultMaxBytes;
  char* end = nullptr;
  const unsigned long long v = std::strtoull(env, &end, 10);
  if (end == env || *end != '\0' || v == 0) return kDefaultMaxBytes;  // unreadable: the default (Python warns)
  return static_cast<std::uint64_t>(v);
}

std::atomic<std::uint64_t>& limit() {
  static std::atomic<std::uint64_t> v{initial_max_bytes()};
  return v;
}

std::string human(double bytes) {
  const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  int u = 0;
  while (bytes >= 1024.0 && u < 6) {
    bytes /= 1024.0;
    ++u;
  }
  char buf[64];
  std::snprintf(buf, sizeof buf, bytes < 10 ? "%.2f %s" : "%.0f %s", bytes, units[u]);
  return buf;
}
}  // namespace

std::uint64_t max_bytes() { return limit().load(std::memory_order_relaxed); }

void set_max_bytes(std::uint64_t bytes) {
  HMMOTION_CHECK_ARG(bytes >= 1, "max_bytes", "expected a positive number of bytes, got ", bytes);
  limit().store(bytes, std::memory_order_relaxed);
}

bool allocation_fits(double count, double bytes_per_item, double fixed_bytes) {
  const double need = count * bytes_per_item + fixed_bytes;
  return count >= 0.0 && std::isfinite(need) && need <= static_cast<double>(max_bytes());
}

void check_allocation(const char* arg, double count, double bytes_per_item, const char* what, double fixed_bytes) {
  HMMOTION_CHECK_ARG(count >= 0.0 && !std::isnan(count), arg, "expected a non-negative size, got ", count);
  if (allocation_fits(count, bytes_per_item, fixed_bytes)) return;
  const double need = count * bytes_per_item + fixed_bytes;
  char n[64];
  std::snprintf(n, sizeof n, count < 1e18 ? "%.0f" : "%.3g", count);
  throw InvalidArgument(arg, detail::concat(n, " ", what, " need about ", human(need), ", over the memory limit of ",
                                            human(static_cast<double>(max_bytes())),
                                            " (hmmotion.limits.max_bytes / HMMOTION_MAX_BYTES; C++ set_max_bytes)"));
}

}  // namespace hmmotion
