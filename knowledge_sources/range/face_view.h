// Where to put the laser to measure a face of an object's model that no sensor has measured:
// the beam along the face's inward normal, turned toward the vertical as far as the wrist
// needs, and a grid of readings over the face's corners (with a margin) from a window plane
// across the beam, in as many depth layers as the face spans along the beam (the laser reads
// 60-140 mm from its window). Pure functions; thread-safe.
#pragma once

#include <string>
#include <vector>

#include "geometry/pose.h"

namespace aex::knowledge_sources::range {

struct FaceToView {
  geometry::Vec3 point = geometry::Vec3::Zero();    // its centre
  geometry::Vec3 normal = geometry::Vec3::UnitZ();  // outward
  std::vector<geometry::Vec3> corners;
};

struct FaceViewOptions {
  double max_tilt_rad = 0.96;       // of the beam from straight down (55 deg; the wrist: 60)
  double max_incidence_rad = 1.13;  // of the beam on the face (65 deg; the laser: 70)
  double margin_m = 0.006;          // around the face's corners, across the beam
  double step_m = 0.002;            // between readings
  int max_cells = 45;               // readings along a row or a column, at most
  double standoff_m = 0.06, measuring_range_m = 0.08;
  double before_m = 0.012;  // how far in front of the face's nearest corner the first layer reads
  double behind_m = 0.03;   // how far behind its farthest corner the last layer still reads
  int max_layers = 3;
};

struct FaceView {
  bool possible = false;
  std::string why;  // when it is not: which limit stops it, by how much
  geometry::Vec3 beam = -geometry::Vec3::UnitZ();
  geometry::Vec3 along_row = geometry::Vec3::UnitX(), along_col = geometry::Vec3::UnitY();
  double incidence_rad = 0;
  int rows = 0, cols = 0;
  // The window at each layer's first reading (row 0, column 0); the grid spans along_row and
  // along_col (their lengths) from there.
  std::vector<geometry::Vec3> corners;
};

// `tilt_rad`: the beam's tilt from straight down to use when the face's own normal asks for
// more than the options allow (a smaller one looks from higher up, for an arm that cannot
// reach so far out); `turn_rad` turns the beam about the vertical (for the same reason).
FaceView PlanFaceView(const FaceToView& face, const FaceViewOptions& options, double tilt_rad,
                      double turn_rad = 0);

// Whether the point `x` lies inside a view's grid (seen along its beam) shrunk by `inset_m`.
bool ViewCovers(const geometry::Vec3& beam, const geometry::Vec3& corner,
                const geometry::Vec3& along_row, const geometry::Vec3& along_col,
                const geometry::Vec3& x, double inset_m);

}  // namespace aex::knowledge_sources::range
