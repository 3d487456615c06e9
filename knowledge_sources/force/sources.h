// The force plugin's knowledge sources: the wrist force/torque sensor with the arm's guarded
// moves, the tool tip as a probe (reference section 4.3.2 and 5.3.5).
//   force.compliance      press the object's top twice, at a light and a firm force; the
//                         stiffness is the force gained over the depth gained (d6). Compliant
//                         objects (the reference's foam) give way; a rigid one does not move
//                         measurably, and its stiffness is stated as a lower bound.
//   force.surface_normal  touch the top at four points, the corners of a square about the
//                         object's position (section 4.3.2: (x, y), (x + dx, y), (x + dx, y + dy),
//                         (x, y + dy)), the plane by Newell's method (d7) — for an object no
//                         other mechanism has found a surface of (the laser unavailable); the
//                         wrist's force direction at each touch is kept with it. With the wrist
//                         calibrated, four pushes at the square's middle from four sides give
//                         the force normal too (force_normal.h), weighted in by its error.
//   force.calibration     the wrist's scale factors and friction from pushes on faces of known
//                         normal, on request (calibration.h).
#pragma once

#include "knowledge_sources/knowledge_source.h"

namespace aex::knowledge_sources::force {

void AddForceSources(KnowledgeSourceList* list);

}  // namespace aex::knowledge_sources::force
