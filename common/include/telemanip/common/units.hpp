#pragma once
// Angle units: one definition of pi and of the degree for the whole project.
#include <numbers>

namespace telemanip {

inline constexpr double kPi = std::numbers::pi;
inline constexpr double kDegToRad = kPi / 180.0;  // [rad/deg]
inline constexpr double kRadToDeg = 180.0 / kPi;  // [deg/rad]

}  // namespace telemanip
