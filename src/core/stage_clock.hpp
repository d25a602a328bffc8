#pragma once
// The always-on per-stage timing shared by the detectors (private to the library).

#include <chrono>

namespace fieldline::detail {

using StageClock = std::chrono::steady_clock;

inline double microseconds(StageClock::time_point from, StageClock::time_point to) {
  return std::chrono::duration<double, std::micro>(to - from).count();
}

}  // namespace fieldline::detail
