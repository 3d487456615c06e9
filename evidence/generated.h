// Generated scenes (`aexd sim random`) explored and judged object by object: each object's model
// against its truth, and whether the arm and the sensors could reach every face it has. The
// generality report (bench/generality.cc) and the sample test (tests/evidence/) both use it.
//
// Not thread-safe: one call explores one scene in this thread.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "base/status.h"
#include "drivers/sim/random_scene.h"
#include "evidence/run.h"

namespace aex::evidence {

struct GeneratedObject {
  std::string scene, id;  // the scene's name, the object's id in the truth
  std::string category;   // as reported ("" when no object of the report is it)
  bool found = false;     // some object of the report is it (the first one counts)
  bool modelled = false;  // with a solid model to compare
  // Every face is reachable (by the truth's reachability), the one it rests on aside.
  bool all_reachable = true;
  bool exact = false;  // surfaces, vertices and parallel pairs as the truth's
  int surfaces = 0, truth_surfaces = 0, vertices = 0, truth_vertices = 0;
  double normal_mean_deg = 0, normal_max_deg = 0, vertex_rms_mm = 0, iou = 0;

  // What issue #12 asks of every object of the sample: exact, the normal error's mean within
  // 1 deg, the vertices' RMS error within 2 mm, the volume overlap 0.9 and more.
  bool MeetsTheAims() const {
    return modelled && exact && normal_mean_deg <= 1.0 && vertex_rms_mm <= 2.0 && iou >= 0.9;
  }
};

struct GeneratedRun {
  std::vector<GeneratedObject> objects;  // one per object of the truth, in its order
  // Objects of the report beyond one per object of the truth: a second model of one (an object
  // seen as two), or one that is no object of the truth.
  int extra_objects = 0;
  double actions = 0, robot_s = 0;  // of the whole exploration
};

struct GeneratedOptions {
  drivers::sim::RandomKind kind = drivers::sim::RandomKind::kConvex;
  uint64_t seed = 0;
  // 0: the scene as generated; k > 0: its noise, the arm's repeatability and the calibration
  // drawn anew (the scene's seed plus k million).
  int draw = 0;
  std::string work_dir;  // where the scene file is written
};

// Generates the scene, explores it with `aexd explore`'s engine in auto mode on the default
// sensor profile, and judges each object. Errors: a scene the generator cannot make, an
// exploration that fails, a work directory that cannot be written.
Result<GeneratedRun> ExploreGenerated(const Paths& paths, const GeneratedOptions& options);

}  // namespace aex::evidence
