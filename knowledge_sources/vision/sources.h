// The vision plugin's knowledge sources: the camera over the workspace.
//   vision.localize_objects  the reference's first look at the cell (section 4.1): one image,
//                            dynamic thresholding, labelling; the object count, each object's
//                            position and 2-D box, and their relative positions (d1-d4).
//   vision.check_pose        an object whose pose is in doubt (object.pose_doubt: sensing after
//                            a contact contradicts what was measured before it) seen again: where
//                            it was (the doubt rejected), or moved (a new entity at its new
//                            position, what was measured on the old one superseded).
#pragma once

#include "knowledge_sources/knowledge_source.h"

namespace aex::knowledge_sources::vision {

void AddVisionSources(KnowledgeSourceList* list);

}  // namespace aex::knowledge_sources::vision
