// Planar patches of a range image by region growing under the sensor's noise model: the
// improvement on the reference's gradient segmentation (segmentation.h) that assumes nothing of
// the surfaces' directions, so that a sloped top, the two sides of a ridge, the levels of a
// stepped object and faces seen obliquely each become a patch of their own.
//
//  1. Each reading's neighbourhood (5 x 5) is fitted with a least-squares plane; where its rms
//     is within the noise, the reading is a seed (inside a face, away from its edges).
//  2. From the smoothest seed not yet taken, a region grows to the 4-neighbours that lie within
//     the inlier band of the region's plane (refitted by least squares as it grows). Two faces
//     that meet at an edge part there: a reading beyond the edge leaves the band within a
//     fraction of a millimetre, so no patch is averaged across an edge.
//  3. Each region is fitted once more by least squares on its inliers; regions with too few
//     readings, and the table, are dropped.
//
// The inlier band is `sigmas` times the reading noise, or `floor_m` when that is larger (the
// quantisation and the pose error of one image). Pure functions; thread-safe.
#pragma once

#include <vector>

#include "geometry/plane.h"
#include "knowledge_sources/range/segmentation.h"

namespace aex::knowledge_sources::range {

struct PatchOptions {
  double noise_m = 0.00005;  // the reading noise (rules/sensor_profiles.json: range.noise_m)
  double sigmas = 4;
  double floor_m = 0.0002;
  int min_points = 20;
  double table_band_m = 0.0015;  // a patch this close to the table, facing up, is the table
};

struct PlanarPatch {
  geometry::Plane plane;  // normal toward the sensor (up for an image looking down)
  std::vector<geometry::Vec3> points;
  double rms_m = 0;
};

struct PatchSegmentation {
  std::vector<int> labels;  // per pixel: the patch's index + 1, 0 for none
  std::vector<PlanarPatch> patches;
};

PatchSegmentation SegmentPlanarPatches(const RangeImage& image, double table_z,
                                       const PatchOptions& options = {});

// The same for the readings of a grid taken with the beam along any direction (a view of a
// face from the side): row-major points in the robot frame, `valid` per reading, the normals
// turned toward `toward_sensor` (minus the beam). Nothing is taken for the table here.
struct PointGrid {
  int rows = 0, cols = 0;
  std::vector<geometry::Vec3> points;
  std::vector<bool> valid;
  geometry::Vec3 toward_sensor = geometry::Vec3::UnitZ();
};
PatchSegmentation SegmentPointGrid(const PointGrid& grid, const PatchOptions& options = {});

// Whether `patch` is the table at height `table_z`: its normal's z at least `least_normal_z`
// and its plane, over the middle of its points, within `band_m` of the table. (Not its offset
// over the frame's origin: a patch of the table tilted 0.4 deg by its noise, 0.25 m out,
// stands 1.6 mm higher there than where it was read.)
bool IsTablePatch(const PlanarPatch& patch, double table_z, double band_m, double least_normal_z);

}  // namespace aex::knowledge_sources::range
