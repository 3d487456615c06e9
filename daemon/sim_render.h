// `aexd sim render`: writes what each simulated sensor sees of a scene as PNG files, so that a
// person can look at the simulated cell before trusting it: camera.png (the camera's image),
// range.png (a range grid over the workspace as a depth image, nearer is brighter, no return
// black) and tactile.png (the pad pressed on the middle of the first object, one taxel per
// 16 x 16 pixel block).
#pragma once

#include <string>

#include "base/status.h"

namespace aex::daemon {

struct RenderSummary {
  std::string text;  // what was written, for the operator
};

Result<RenderSummary> RenderScene(const std::string& scene_path, const std::string& out_dir,
                                  const std::string& rules_dir, int grid = 100);

}  // namespace aex::daemon
