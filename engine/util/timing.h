#pragma once
// Wall times of the engine's stages, in milliseconds, as every report gives them.

#include <chrono>

namespace saccade {

using SteadyClock = std::chrono::steady_clock;

/// Milliseconds from `from` to `to`.
inline double MsBetween(SteadyClock::time_point from, SteadyClock::time_point to) {
  return std::chrono::duration<double, std::milli>(to - from).count();
}

/// Milliseconds since `since`.
inline double MsSince(SteadyClock::time_point since) { return MsBetween(since, SteadyClock::now()); }

/// Seconds since `since` (the run times of whole sessions and experiments).
inline double SecondsSince(SteadyClock::time_point since) { return MsSince(since) / 1000; }

}  // namespace saccade
