// A synthetic imprint for the tactile tests: the 10 x 16 pad at 2.54 mm pitch pressed flat,
// facing down, with its centre over (x, y) at height z; a taxel reads 1 where `on` says there
// is something under it, 0 elsewhere, plus Gaussian noise of `noise` (none by default).
#pragma once

#include <algorithm>
#include <cmath>
#include <random>

#include "drivers/devices.h"

namespace aex::testing {

inline constexpr double kPadPitch = 0.00254;

template <typename On>
drivers::TactileImprint FlatImprint(const geometry::Vec2& centre, double z, On on, double noise = 0,
                                    uint64_t seed = 1) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0, noise > 0 ? noise : 1);
  drivers::TactileImprint t;
  t.pitch_m = kPadPitch;
  t.base_T_pad = geometry::Pose::FromRpy(geometry::Vec3(centre.x(), centre.y(), z), M_PI, 0, 0);
  t.pressure.resize(t.rows * t.cols);
  for (int r = 0; r < t.rows; ++r) {
    for (int c = 0; c < t.cols; ++c) {
      const geometry::Vec3 at =
          t.base_T_pad * geometry::Vec3((c - 7.5) * kPadPitch, (r - 4.5) * kPadPitch, 0);
      const double v =
          (on(geometry::Vec2(at.x(), at.y())) ? 1.0 : 0.0) + (noise > 0 ? n(rng) : 0.0);
      t.pressure[r * t.cols + c] = static_cast<float>(std::clamp(v, 0.0, 1.0));
    }
  }
  return t;
}

}  // namespace aex::testing
