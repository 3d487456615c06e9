// force.calibration: the wrist sensor's calibration (section 4.3.2, equations 4.13-4.18), run
// on the workspace when the operator asks for it (the scheduling rule calibrate-on-request
// holds it back otherwise). It pushes the tool onto at least ten training faces whose normals
// the blackboard knows (verified by the laser, or known within half a degree), from several
// sides, at tilts outside the friction cone and with the tool rolled, fits the three scale
// factors and the friction coefficient (force_normal.h), and tests the result as the reference
// did (its Table 4.3) on up to ten further faces: each one's normal from four touched points and
// from the corrected force of four pushes, beside the normal the blackboard knows. The
// calibration is the workspace's "workspace.force_calibration", with its date, residual, the
// faces it used and the tests; force.surface_normal corrects its readings by it and the
// scheduler rates the force's normals by its residual.
#pragma once

#include <memory>

#include "knowledge_sources/knowledge_source.h"

namespace aex::knowledge_sources::force {

std::unique_ptr<KnowledgeSource> MakeCalibrationSource();

}  // namespace aex::knowledge_sources::force
