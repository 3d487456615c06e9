// Posting what a look at the whole cell found (d1-d4): the object count, one new object per
// find with its position and box, and the relative positions. Shared by the knowledge sources
// that localise objects (the camera's, and the laser's workspace scan when there is no camera).
#pragma once

#include <vector>

#include "blackboard/action_batch.h"
#include "geometry/box.h"

namespace aex::knowledge_sources {

struct FoundEntity {
  geometry::Vec3 position = geometry::Vec3::Zero();
  geometry::Box3 bbox;
};

// `position_covariance`: 3 x 3 row-major, for every position; `count_confidence` for the count.
void PostFoundObjects(blackboard::EntityId workspace, const std::vector<FoundEntity>& found,
                      const std::vector<double>& position_covariance, double count_confidence,
                      blackboard::ActionBatch* batch);

}  // namespace aex::knowledge_sources
