#pragma once

namespace sqgrasp {

/// π and π/2, to double precision (the value of M_PI, without
/// relying on <cmath> extensions).
inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kHalfPi = 0.5 * kPi;

/// Degrees to radians and back, computed as x·π/180 and x·180/π (in that
/// order of operations, so results match code that wrote the product out).
constexpr double DegreesToRadians(double degrees) { return degrees * kPi / 180.0; }
constexpr double RadiansToDegrees(double radians) { return radians * 180.0 / kPi; }

}  // namespace sqgrasp
