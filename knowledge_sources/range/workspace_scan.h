// Objects in a coarse range image of the whole workspace (reference section 5.5, the
// graceful-degradation experiment: the laser stands in for the camera). Readings higher than
// `min_height_m` over the table are object; a reading with no return next to object readings
// counts as object too (the steep sides of an object give none); connected regions of at least
// `min_pixels` are objects. Each gives its centroid (x, y of the region; z its height there),
// its 3-D box (the region's extent, half a grid step out, from the table to its highest
// reading) and its size in readings.
//
// Pure function; thread-safe.
#pragma once

#include <vector>

#include "geometry/box.h"
#include "knowledge_sources/range/segmentation.h"

namespace aex::knowledge_sources::range {

struct WorkspaceScanOptions {
  double min_height_m = 0.001;  // twenty times the laser's noise
  int min_pixels = 4;
};

struct FoundObject {
  geometry::Vec3 position = geometry::Vec3::Zero();
  geometry::Box3 bbox;
  int pixels = 0;
};

std::vector<FoundObject> FindObjects(const RangeImage& image, double table_z,
                                     const WorkspaceScanOptions& options = {});

}  // namespace aex::knowledge_sources::range
