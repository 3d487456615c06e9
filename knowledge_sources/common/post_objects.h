// What several modalities' knowledge sources share about the workspace: the table height, an
// object's position and box, and
// posting what a look at the whole cell found (d1-d4): the object count, one new object per
// find with its position and box, and the relative positions (the camera's localisation, and
// the laser's workspace scan when there is no camera).
#pragma once

#include <optional>
#include <vector>

#include "blackboard/action_batch.h"
#include "blackboard/state.h"
#include "geometry/box.h"

namespace aex::knowledge_sources {

struct FoundEntity {
  geometry::Vec3 position = geometry::Vec3::Zero();
  geometry::Box3 bbox;
};

// The bounds of the workspace `entity` is in; none when none is known.
std::optional<geometry::Box3> WorkspaceBounds(const blackboard::State& state,
                                              blackboard::EntityId entity);

// The table height under `entity` (from its workspace's bounds; 0 when none is known).
double TableZ(const blackboard::State& state, blackboard::EntityId entity);

// The object's position and box; without them the batch fails ("target vanished: ...").
bool ReadObject(const blackboard::State& state, blackboard::EntityId object,
                blackboard::ActionBatch* batch, geometry::Vec3* position, geometry::Box3* box);

// `position_covariance`: 3 x 3 row-major, for every position; `count_confidence` for the count.
void PostFoundObjects(blackboard::EntityId workspace, const std::vector<FoundEntity>& found,
                      const std::vector<double>& position_covariance, double count_confidence,
                      blackboard::ActionBatch* batch);

}  // namespace aex::knowledge_sources
