// How the evidence's documents write a number. Pure; thread-safe.
#pragma once

#include <cstdio>
#include <string>

namespace aex::evidence {

// `v` with `digits` after the point.
inline std::string Num(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

}  // namespace aex::evidence
