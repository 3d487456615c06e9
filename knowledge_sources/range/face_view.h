// Where to put the laser to measure faces of an object's model that no sensor has measured or
// verified: a beam that meets them within the laser's incidence limit (the face's own inward
// normal, turned toward the vertical as far as the wrist needs, or a direction that sees
// several faces at once), and a grid of readings over their corners (with a margin) from a
// window plane across the beam, in as many depth layers as they span along the beam (the
// laser reads 60-140 mm from its window). Pure functions; thread-safe.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "geometry/box.h"
#include "geometry/plane.h"
#include "geometry/pose.h"

namespace aex::knowledge_sources::range {

struct FaceToView {
  geometry::Vec3 point = geometry::Vec3::Zero();    // its centre
  geometry::Vec3 normal = geometry::Vec3::UnitZ();  // outward
  std::vector<geometry::Vec3> corners;
  double area_m2 = 0;
  int64_t surface = 0;  // the surface measured there (not verified), 0 for a box face
  bool part = false;    // a part of a measured face that no measurement came near
  int64_t across = 0;   // the surface this face would be across from (material in front of it)
};

struct FaceViewOptions {
  double max_tilt_rad = 0.96;       // of the beam from straight down (55 deg; the wrist: 60)
  double max_incidence_rad = 1.13;  // of the beam on a face it is to measure (65; the laser: 70)
  // For a part of a face that no measurement came near, which nothing else sees: the wrist's
  // own limit (the arm's check of the flange's pose, which the laser's calibration turns by up
  // to 0.5 deg from the beam, decides), then 0.5 deg inside it; and the laser's, less its
  // calibration.
  double part_max_tilt_rad = 1.0472;      // 60 deg
  double part_inside_tilt_rad = 0.0087;   // 0.5 deg
  double part_max_incidence_rad = 1.213;  // 69.5 deg
  double margin_m = 0.006;                // around the faces' corners, across the beam
  double step_m = 0.002;                  // between readings, at least
  int max_cells = 45;                     // readings along a row or a column, at most
  double standoff_m = 0.06, measuring_range_m = 0.08;
  double before_m = 0.012;  // how far in front of the nearest corner the first layer reads
  double behind_m = 0.03;   // how far behind the farthest corner the last layer still reads
  int max_layers = 3;
};

// The beam along the face's inward normal, or tilted `tilt_rad` from straight down toward it
// (and turned `turn_rad` about the vertical) when the normal is farther from the vertical than
// that; nullopt-like (`why` set, a zero vector returned) when the beam would then meet the face
// beyond the incidence limit.
geometry::Vec3 BeamFor(const FaceToView& face, const FaceViewOptions& options, double tilt_rad,
                       double turn_rad, std::string* why);

// The angle at which `beam` meets a face with outward `normal`.
double Incidence(const geometry::Vec3& beam, const geometry::Vec3& normal);

// Directions to look from at `first`: its own (BeamFor at the wrist's tilt), from higher up
// and turned, then straight down and two rings (35 and 55 deg) of twelve each, all within the
// incidence limit on `first`.
std::vector<geometry::Vec3> CandidateBeams(const FaceToView& first, const FaceViewOptions& options);

struct FaceView {
  geometry::Vec3 beam = -geometry::Vec3::UnitZ();
  geometry::Vec3 along_row = geometry::Vec3::UnitX(), along_col = geometry::Vec3::UnitY();
  int rows = 0, cols = 0;
  // The window at each layer's first reading (row 0, column 0); the grid spans along_row and
  // along_col (their lengths) from there.
  std::vector<geometry::Vec3> corners;
};

// The grid that sees every corner of `faces` along `beam`.
FaceView PlanView(const std::vector<FaceToView>& faces, const geometry::Vec3& beam,
                  const FaceViewOptions& options);

// Whether the point `x` lies inside a view's grid (seen along its beam) shrunk by `inset_m`.
bool ViewCovers(const geometry::Vec3& beam, const geometry::Vec3& corner,
                const geometry::Vec3& along_row, const geometry::Vec3& along_col,
                const geometry::Vec3& x, double inset_m);

// What may stand between a face and the laser: another object as the half-spaces n·x <= d of
// its convex model, or of its box where it has no convex model.
using Solid = std::vector<geometry::Plane>;

// The share of `face`'s samples (its centre, and its corners drawn a quarter of the way to the
// centre) from which the way back toward the laser, against `beam` and `reach_m` long, meets no
// solid: where a neighbour stands in front of a face (an undercut facing it), a look from the
// face's own direction reads the neighbour, one turned past it the face.
double ClearShare(const FaceToView& face, const geometry::Vec3& beam,
                  const std::vector<Solid>& solids, double reach_m);

// The face a plane `cut` (outward) would make on a convex model, its `planes` closed by the
// table at height `table` and a box 100 mm around `around`: the corners of the cut, on the
// plane, counter-clockwise seen from outside; empty where the plane cuts nothing off. Where a
// face the model misses is suspected, the look is aimed there, between its foot and the faces
// above it.
std::vector<geometry::Vec3> CutOfTheModel(const std::vector<geometry::Plane>& planes, double table,
                                          const geometry::Plane& cut, const geometry::Box3& around);

// Where table readings inside an object's convex model say that the model misses a face that
// meets the table (an undercut below a side the model carries down to the table): the line on
// the table that bounds those readings on the object's side is the missing face's foot. Of the
// directions 1 deg apart within `max_turn_rad` of `azimuth_rad` (the outward direction, in plan,
// of the model's face above them), the one with the most readings within `band_m` of the line
// that every reading lies outside of; nullopt when fewer than `least_readings` lie on it or they
// span less than `least_length_m` along it.
struct FootOptions {
  double max_turn_rad = 1.309;  // 75 deg
  double band_m = 0.001;
  int least_readings = 8;
  double least_length_m = 0.008;
};
struct FootLine {
  double azimuth_rad = 0;  // the missing face's outward direction in plan
  geometry::Vec3 a = geometry::Vec3::Zero(), b = geometry::Vec3::Zero();  // its ends, on the line
  int readings = 0;                                                       // within band_m of it
};
std::optional<FootLine> FootOfMissingFace(const std::vector<geometry::Vec3>& inside,
                                          double azimuth_rad, const FootOptions& options = {});

}  // namespace aex::knowledge_sources::range
