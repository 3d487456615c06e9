// Object localisation in a camera image (reference section 4.1): the image is split at the
// dynamic thresholds, the pixels whose class differs from the table's are grouped into
// connected regions (OpenCV), small regions and regions touching the image border are dropped,
// and each region's centroid and 2-D bounding box are taken to the robot frame where the
// pixel's line of sight meets the table plane. Produces what d1-d4 need: the object count,
// their positions, their 2-D boxes (and relative positions follow from the positions).
//
// Pure function of the frame; thread-safe.
#pragma once

#include <vector>

#include "base/status.h"
#include "drivers/devices.h"
#include "geometry/box.h"
#include "knowledge_sources/vision/dynamic_threshold.h"

namespace aex::knowledge_sources::vision {

struct Region {
  int pixels = 0;
  geometry::Vec2 centroid_px = geometry::Vec2::Zero();
  geometry::Vec3 position = geometry::Vec3::Zero();  // robot frame, on the table plane
  geometry::Box3 bbox;                               // 2-D box on the table plane (flat in z)
};

struct Localization {
  HistogramFeatures histogram;
  int table_class = 0;
  std::vector<Region> regions;     // largest first
  drivers::GreyImage thresholded;  // 255 where an object is, 0 elsewhere: kept as an observation
};

struct LocalizeOptions {
  ThresholdOptions thresholds;
  int min_region_px = 40;
  // The workspace's footprint on the table: a pixel whose line of sight meets the table outside
  // it is not an object (the floor beyond the table is as dark as a shadow, and an object near
  // the table's edge would merge with it). Empty: the whole image.
  geometry::Box2 table_area;
};

// Errors (a failed outcome with a reason): an empty image; an image with no threshold (one
// grey level: dark, saturated or empty scene).
Result<Localization> LocalizeObjects(const drivers::CameraFrame& frame, double table_z,
                                     const LocalizeOptions& options = {});

// Which region of a new localisation is the object last seen at `was` with the 2-D box `was_box`:
// the nearest one within `within_m` whose box's sides are within 30 % of the old box's (the same
// shape on the table) and that is not nearer to another object's last position (`others`).
// -1 when none is.
int MatchRegion(const std::vector<Region>& regions, const geometry::Vec3& was,
                const geometry::Box3& was_box, const std::vector<geometry::Vec3>& others,
                double within_m);

}  // namespace aex::knowledge_sources::vision
