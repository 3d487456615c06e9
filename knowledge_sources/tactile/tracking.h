// Edge tracking (reference section 4.3.3): once a probe has seen an edge of a face, the pad is
// turned so that its long side runs along the edge and centred on it (half the pad over the
// face), pressed again to verify the alignment, and moved along the edge at regular intervals;
// each imprint's edge points join the edge's line, fitted over all of them. Where an imprint
// shows the contact turning onto another line ahead, the pad has met a vertex: the next edge
// starts there and is followed the same way, around the face (counter-clockwise, the face on
// the pad's left), until the edge it began on comes round again. Where the edge ends inside the
// pad with no line turning off it (a reflex corner, whose next edge runs out over the pad's
// outer half), the pad is turned across the edge at its end to see where the next one goes.
// Unlike the reference, the pad runs 20 deg off the edge rather than along it: an edge along
// the rows falls between the same two rows from end to end and is known to half a taxel; a
// skewed one crosses the rows every few taxels and its staircase places it to a fraction of one
// (a 60 mm edge within 1 deg, its corners within 1 mm, on 2.54 mm taxels); an edge shorter
// than the pad gets one more press at its middle with the pad turned the other way.
// The reference's monitoring of the sensor's alignment: an imprint whose edge lies more than
// 1.5 taxels from where the pad was put (the edge drifting across successive imprints, a pad
// misaligned by the arm or by a coarse first line) has the pad re-centred on the edge and
// pressed again; an imprint with no edge where the line runs (contact lost) is retried from
// half a step back, at most twice in a row.
//
// The pad itself is a callback, so the tracking runs as well on the simulator's pad as on
// imprints drawn from a known face. Pure otherwise; thread-safe.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "base/status.h"
#include "knowledge_sources/tactile/edges.h"

namespace aex::knowledge_sources::tactile {

// The pad pressed flat on the face with its centre at `centre` and its long side (its x axis)
// along `along`, both in the face frame: where its contact stopped (BoundaryOf; none when
// nothing at the face's height was under the pad).
using PressOnFace = std::function<Result<BoundaryPoints>(const geometry::Vec2& centre,
                                                         const geometry::Vec2& along)>;

struct TrackOptions {
  double step_m = 0.008;  // along the edge between presses (the pad is 40 mm long)
  int max_presses = 48;
  int max_edges = 12;
};

struct TrackedFace {
  FacePolygon polygon;  // the edges in the order tracked (counter-clockwise), as FacePolygon
  bool closed = false;  // the tracking came round to the edge it began on
  int presses = 0;
  int recentred = 0;                // presses repeated with the pad re-centred on the edge
  int retried = 0;                  // presses repeated half a step back after contact was lost
  std::vector<std::string> events;  // what happened, in order: for the observation
};

// Tracks the face's edges from `first`, an edge a probe imprint centred at `seen_at` showed.
// Fails only when the pad does (its error); a tracking that could not go on is returned
// with closed false and what it found.
Result<TrackedFace> TrackEdges(const EdgeLine& first, const geometry::Vec2& seen_at, double pitch_m,
                               const PressOnFace& press, const TrackOptions& options = {});

}  // namespace aex::knowledge_sources::tactile
