#pragma once
// Constants shared by the whole engine.

#include <numbers>

namespace wavelux {

inline constexpr double kPi = std::numbers::pi;
inline constexpr double kInvPi = std::numbers::inv_pi;
inline constexpr double kTwoPi = 2 * std::numbers::pi;

}  // namespace wavelux
