#pragma once

#include <chrono>

namespace sqgrasp {

/// Wall time since construction, on the monotonic
/// clock: what every timing_ms and time_ms field reports.
class Stopwatch {
 public:
  using Clock = std::chrono::steady_clock;

  Stopwatch() : start_(Clock::now()) {}

  Clock::time_point start() const { return start_; }
  /// Milliseconds since the start.
  double ElapsedMs() const { return MillisecondsBetween(start_, Clock::now()); }
  /// Seconds since the start.
  double ElapsedSeconds() const { return 1e-3 * ElapsedMs(); }

  /// Milliseconds from `from` to `to`.
  static double MillisecondsBetween(Clock::time_point from, Clock::time_point to) {
    return std::chrono::duration<double, std::milli>(to - from).count();
  }

 private:
  Clock::time_point start_;
};

}  // namespace sqgrasp
