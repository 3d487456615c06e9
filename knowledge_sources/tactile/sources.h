// The tactile plugin's knowledge sources: the 10 x 16 pad (reference section 4.3).
//   tactile.composite_imprint  a thin object (a key, a wrench: too thin for a solid model) is
//                              pressed at its position and then wherever its imprint runs off
//                              the pad, half a pad on, from a last-in-first-out stack of places
//                              (section 4.3.1); the imprints are registered by least-squared
//                              cross-correlation and combined into one composite imprint,
//                              posted with its outline, area, length and width (object.imprint).
//   tactile.trace_edges        the edges and vertices of a face turned up (section 4.3.3): the
//                              pad pressed flat on it from its middle outward in sixteen
//                              directions until the imprint shows the face ending; each edge
//                              by Hough transform and minimum squared error, the sides merged
//                              in order, consecutive ones meeting at the vertices (edge.pose,
//                              edge.length, vertex.location).
//   tactile.compliance         the object's stiffness from two presses of its top, light and
//                              firm: the pad's travel past first contact less its own taxels'
//                              give (object.compliance) — the compliance test for a cell
//                              whose wrist sensor is out.
//   tactile.surface_type       one flat press of the top, its imprint classified (flat, an
//                              edge, a corner, curved: imprint_type.h): planar or curved
//                              (object.surface_type).
#pragma once

#include "knowledge_sources/knowledge_source.h"

namespace aex::knowledge_sources::tactile {

void AddTactileSources(KnowledgeSourceList* list);

}  // namespace aex::knowledge_sources::tactile
