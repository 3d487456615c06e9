// Surface type from a line profile by recursive least-squares line fitting (reference section
// 4.2.1, steps 1-6): a line grows point by point while its least-squares fit does not turn by
// more than turn_threshold_rad and the new point lies within residual_threshold_m of it; then
// a new line starts. Lines of fewer than four points are dropped; runs of short lines whose
// directions change little from one to the next are one curved surface; the other lines are
// planar surfaces.
//
// Pure function; thread-safe.
#pragma once

#include <string>
#include <vector>

#include "geometry/pose.h"

namespace aex::knowledge_sources::range {

struct LineFitOptions {
  double turn_threshold_rad = 0.12;      // ~7 deg
  double residual_threshold_m = 0.0003;  // 6 sigma of the laser's 0.05 mm noise
  int min_points = 4;                    // step 5
  int short_line_points = 14;            // lines this short may be part of a curve (step 6)
  double curve_turn_rad = 0.6;           // consecutive short lines turning less than this
};

struct ProfileSurface {
  std::string type;         // "planar" or "curved"
  int first = 0, last = 0;  // point indices
  double angle_rad = 0;     // direction of the line (planar), of its chord (curved)
  int lines = 1;            // fitted lines it is made of
};

// `points`: (position along the scan, height or range), in order along the scan.
std::vector<ProfileSurface> FitProfile(const std::vector<geometry::Vec2>& points,
                                       const LineFitOptions& options = {});

}  // namespace aex::knowledge_sources::range
