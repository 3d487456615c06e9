// The range plugin's knowledge sources (reference section 4.2 and 5.5), each a mechanism of
// the point laser:
//   range.centroid_height  a point measurement at the 2-D centroid makes the position 3-D (d3)
//   range.surface_type     one line profile across the object, line fitting (4.2.1; d5)
//   range.surface_count    orthogonal coarse scans 0.25 in apart (4.2.2): the number of
//                          surfaces, the 3-D box (d4), a camera's position made 3-D (d3), and
//                          the scans' planar pieces grouped into surfaces with their points
//   range.surface_normal   three points within 0.5 in on a surface, Newell's method (4.2.3; d7)
//   range.verify_surface   the beam turned onto a hypothesised surface, its plane measured:
//                          verified, or corrected (5.3.1; d7, d8)
//   range.segment_image    a range image of the object segmented into surfaces (4.2.4)
//   range.side_surfaces    the faces under the outline of what the scans measured, each
//                          measured with the beam tilted toward it, and the base on the table
//   range.scan_workspace   a coarse range image of the whole cell finds the objects when the
//                          camera cannot (5.5; d1-d4)
#pragma once

#include <cstddef>

#include "knowledge_sources/knowledge_source.h"

namespace aex::knowledge_sources::range {

void AddRangeSources(KnowledgeSourceList* list);

// How many views range.view_faces takes of one object, at most: the faces of a many-faced
// object and the parts of them that no measurement came near can take more than 16
// (random-convex-1050's 16 faces did in every draw, and stopped with a face it had suspected
// unlooked at).
inline constexpr size_t kMaxViewsOfAnObject = 24;

}  // namespace aex::knowledge_sources::range
