// Degrees and radians. Code and the database work in radians; reports and messages may show
// degrees in fields and words that say so (`_deg`). Pure functions.
#pragma once

#include <cmath>

namespace aex::geometry {

constexpr double Radians(double degrees) { return degrees * (M_PI / 180.0); }
constexpr double Degrees(double radians) { return radians * (180.0 / M_PI); }

}  // namespace aex::geometry
