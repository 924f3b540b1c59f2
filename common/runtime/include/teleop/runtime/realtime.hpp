// Real-time placement of the node's threads. Header-only, Linux.
#pragma once

#include <pthread.h>
#include <sched.h>

#include <cstddef>

namespace teleop::runtime {

/// Pins the calling thread (the control loop) and `helper` (its I/O thread) to the CPU the
/// caller is running on. Under SCHED_FIFO the loop's per-tick wake-up of an I/O thread idling
/// on another vCPU costs a cross-CPU wake-up, several times the same-CPU one (BENCHMARKS.md
/// section 3); on the loop's own CPU the I/O thread runs once the loop sleeps and the loop
/// pre-empts it at the next deadline. Returns the CPU, or -1 if the placement failed (nothing
/// pinned).
inline int pinBesideCaller(pthread_t helper) {
  const int cpu = sched_getcpu();
  if (cpu < 0) return -1;
  cpu_set_t one;
  CPU_ZERO(&one);
  CPU_SET(static_cast<std::size_t>(cpu), &one);
  cpu_set_t before;
  CPU_ZERO(&before);
  if (pthread_getaffinity_np(pthread_self(), sizeof before, &before) != 0) return -1;
  if (pthread_setaffinity_np(pthread_self(), sizeof one, &one) != 0) return -1;
  if (pthread_setaffinity_np(helper, sizeof one, &one) != 0) {
    pthread_setaffinity_np(pthread_self(), sizeof before, &before);
    return -1;
  }
  return cpu;
}

}  // namespace teleop::runtime
