// Random scenes for testing the exploration on shapes nobody tuned for (`aexd sim random`):
// a seed gives the same scene every time.
//
//  - convex: a box of 15-120 mm along each axis (low plates to tall towers) cut by random
//    planes, 5-20 faces, some sloped, some undercut (facing down as far as 40 degrees below
//    the horizon); every face at least 15 mm across and every edge at least 10 mm long, the
//    faces that meet at an edge at least 25 degrees apart and no edge sharper than 25 degrees,
//    and the object standing on its bottom face;
//  - concave: unions of two or three boxes or a box and a wedge: an L, a T or a U (in plan or
//    standing), a step, a notch, a wedge on a block; every arm, step and notch at least 15 mm;
//  - mixed: either, half and half.
// One to four objects on the reference's 305 x 305 mm table at random positions and yaws, at
// least 10 mm apart (some as close as that), inside the workspace. Every scene passes the
// scene format's checks (it is parsed back before it is returned).
#pragma once

#include <cstdint>
#include <string>

#include "base/status.h"
#include "drivers/sim/scene.h"

namespace aex::drivers::sim {

enum class RandomKind { kConvex, kConcave, kMixed };
// "convex", "concave" or "mixed".
Result<RandomKind> ParseRandomKind(const std::string& text);

struct RandomSceneOptions {
  uint64_t seed = 1;
  RandomKind kind = RandomKind::kMixed;
  int objects = 0;  // 1-4; 0: one to four, as the seed says
};

// The scene as aex-scene/1 JSON text. Errors: objects outside 1-4.
Result<std::string> RandomSceneJson(const RandomSceneOptions& options, const ProfileKeys& keys);

}  // namespace aex::drivers::sim
