// CLOCK_MONOTONIC in integer nanoseconds (any clock with clockNs), the one clock the node loop, the
// recorder and the benchmarks use (absolute deadlines, stamps, latencies). Header-only, no
// allocation.
#pragma once

#include <cstdint>
#include <ctime>

namespace teleop::runtime {

inline std::int64_t clockNs(clockid_t clock) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

inline std::int64_t monotonicNs() { return clockNs(CLOCK_MONOTONIC); }

inline timespec toTimespec(std::int64_t ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(ns / 1000000000LL);
  ts.tv_nsec = static_cast<long>(ns % 1000000000LL);
  return ts;
}

}  // namespace teleop::runtime
