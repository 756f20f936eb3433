// The clocks every part reads, in one place: the monotonic clock for intervals and deadlines, the
// wall clock for message timestamps (utime fields: microseconds since the Unix epoch). Each call
// is one clock_gettime: noexcept, allocation-free, safe in the 1 kHz tick.
#pragma once

#include <time.h>

#include <cstdint>

namespace heave::clock {

// CLOCK_MONOTONIC [ns]: what the control loop sleeps against.
inline std::int64_t mono_ns() noexcept {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return std::int64_t{ts.tv_sec} * 1000000000 + ts.tv_nsec;
}
inline std::int64_t mono_us() noexcept { return mono_ns() / 1000; }
inline double mono_s() noexcept { return static_cast<double>(mono_ns()) * 1e-9; }

// CLOCK_REALTIME [us since the Unix epoch]: the utime of every LCM message.
inline std::int64_t wall_us() noexcept {
  timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  return std::int64_t{ts.tv_sec} * 1000000 + ts.tv_nsec / 1000;
}

}  // namespace heave::clock
