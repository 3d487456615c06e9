// `aexd sim random`: a generated scene (drivers/sim/random_scene.h) written to a file, and what
// the arm and its sensors can reach of each object's faces, with the limit that stops each
// unreachable one (drivers/sim/reachability.h).
#pragma once

#include <string>

#include "base/status.h"
#include "drivers/sim/random_scene.h"

namespace aex::daemon {

// Writes the scene to `out` ("-": standard output, then the summary goes to standard error)
// and returns the summary: one line per object (faces, reachable), one per unreachable face.
Result<std::string> WriteRandomScene(const drivers::sim::RandomSceneOptions& options,
                                     const std::string& out, const std::string& rules_dir);

// The summary of a scene's reachability, as WriteRandomScene prints it.
Result<std::string> DescribeReachability(const std::string& scene_text, const std::string& name,
                                         const std::string& rules_dir);

}  // namespace aex::daemon
