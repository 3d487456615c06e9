// Is the object still where it was? A contact mechanism can push an object out of place (the
// scene's `dislodge` fault; a real cell's light part). What it measures afterwards then
// contradicts what was measured before: points outside a face measured on the object, or outside
// its box. The data integration cannot tell that from a concavity or a coarse box, so when such
// a contradiction follows a contact with the object since its pose was last confirmed, it posts
// the doubt (object.pose_doubt) for a sensor that sees the whole object to settle
// (vision.check_pose): the reference's chapter 7 diagnosis, made a hypothesis like any other.
//
// Pure functions of the blackboard; thread-safe.
#pragma once

#include <string>
#include <vector>

#include "blackboard/action_batch.h"
#include "blackboard/state.h"

namespace aex::knowledge_sources::integration {

// What the integration found contradicting the object's model, the worst first.
struct Contradiction {
  std::string what;  // "points measured on surface 7 lie 14.0 mm outside surface 55's plane"
  double by_m = 0;   // how far
};

// The contact actions (sensor force or tactile, any outcome) on the object or below it since its
// pose was last confirmed (its first localisation, a pose check, or a doubt already raised).
std::vector<blackboard::ActionId> ContactsSinceConfirmed(const blackboard::State& state,
                                                         blackboard::EntityId object);

// Posts object.pose_doubt on `object` ({"detected", "by_m", "contacts"}) when the worst of
// `found` follows a contact (above); a pose check that stood is superseded by it. Returns
// whether it posted.
bool PostPoseDoubt(const blackboard::State& state, blackboard::EntityId object,
                   const std::vector<Contradiction>& found, blackboard::ActionBatch* batch);

}  // namespace aex::knowledge_sources::integration
