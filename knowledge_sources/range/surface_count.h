// Number of surfaces of an object from orthogonal sets of coarse line scans (reference section
// 4.2.2), and the planar pieces of those scans grouped into the surfaces they lie on.
//
// Per scan line (looking down): the surfaces the line fitting of section 4.2.1 finds above the
// table, plus one for every step in height between neighbouring pieces (a face too steep for
// the beam, seen only as a jump or a gap). Per set of parallel lines, the count found most
// often (ties: the smaller; lines that miss the object do not vote); the estimate is the mean
// of the two sets' counts.
//
// Pure functions; thread-safe.
#pragma once

#include <vector>

#include "geometry/plane.h"
#include "knowledge_sources/range/line_fit.h"

namespace aex::knowledge_sources::range {

struct SurfaceCountOptions {
  LineFitOptions fit;
  double table_band_m = 0.0015;  // a piece this close to the table is the table
  double step_m = 0.002;         // a height change this large between pieces is a face
  double gap_samples = 2.5;      // a gap this many sample spacings wide, with a step, splits a run
};

// A piece of one scan line: a fitted surface above the table, with its points.
struct ScanPiece {
  ProfileSurface surface;
  std::vector<geometry::Vec3> points;
  int line = -1;  // the scan line it was fitted on (-1: not said)
};

struct LineCount {
  int surfaces = 0;               // fitted surfaces above the table + steps
  int steps = 0;                  // of those, steps between pieces
  std::vector<ScanPiece> pieces;  // the fitted surfaces above the table
};

// `heights`: (distance along the line, z) of the valid readings, in order; `points` the same
// readings in the robot frame; `spacing_m` the sample spacing.
LineCount CountLineSurfaces(const std::vector<geometry::Vec2>& heights,
                            const std::vector<geometry::Vec3>& points, double spacing_m,
                            double table_z, const SurfaceCountOptions& options = {});

// The count found most often among the non-zero counts (ties: the smaller); 0 when none.
int ModeOfCounts(const std::vector<int>& counts);

// Step 4: the mean of the two sets' modes.
double EstimateSurfaceCount(const std::vector<int>& along_x, const std::vector<int>& along_y);

// Planar pieces grouped into surfaces: two groups join when one least-squares plane fits all
// their points (rms and worst residual within the limits) and the points spread at least
// 1.5 mm across it (collinear points fit any plane through their line) and the plane is one the
// beam looking down could measure (within the laser's incidence limit), and they touch: a
// piece's points within 7 mm in plan of the group's (region growing across the lines, 6.35 mm
// apart), or the piece on one of the group's lines. Groups made of one scan
// direction only are kept (small faces), with their points. Two pieces of one scan line join
// only where they continue one straight segment (a dropout split it): the pieces of a line
// that crosses two faces all lie in the line's own vertical plane, which would otherwise fit
// them as one "face".
struct PieceGroup {
  std::vector<geometry::Vec3> points;
  int pieces = 0;
  // The points of its pieces whose scan line is said, by line.
  std::vector<std::pair<int, std::vector<geometry::Vec3>>> by_line;
  // The distinct scan lines among its pieces.
  int lines() const { return static_cast<int>(by_line.size()); }
};
std::vector<PieceGroup> GroupPieces(const std::vector<ScanPiece>& pieces,
                                    double rms_limit_m = 0.0004, double worst_limit_m = 0.0012);

// Least-squares plane through points: the plane, its rms and worst residuals, and how far the
// points spread in the plane's second direction (0 for collinear points).
struct PlaneFit {
  geometry::Plane plane;
  double rms_m = 0, worst_m = 0, spread_m = 0;
};
// Errors: fewer than three points.
Result<PlaneFit> FitPlane(const std::vector<geometry::Vec3>& points);

}  // namespace aex::knowledge_sources::range
