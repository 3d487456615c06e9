// Is the object still where it was? A contact mechanism can push an object out of place (the
// scene's `dislodge` fault; a real cell's light part). What it measures afterwards then
// contradicts what was measured before: points outside a face measured on the object, or outside
// its box; or a touch finds nothing where the object should be. The data integration cannot tell
// that from a concavity or a coarse box, so when such a contradiction follows a contact with the
// object since its pose was last confirmed, it posts the doubt (object.pose_doubt) for a sensor
// that sees the whole object to settle (vision.check_pose): the reference's chapter 7 diagnosis,
// made a hypothesis like any other.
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
// `found` follows a contact (above), or when one of those contacts found no contact where the
// model has the object (its action failed "no contact: ..."); a pose check that stood is
// superseded by it. Returns whether it posted.
bool PostPoseDoubt(const blackboard::State& state, blackboard::EntityId object,
                   std::vector<Contradiction> found, blackboard::ActionBatch* batch);

// A contact action on `object` that failed finding no contact, finished after `seq`: the
// data integration has something to settle though nothing was posted.
bool NoContactSince(const blackboard::State& state, blackboard::EntityId object,
                    blackboard::Seq seq);

}  // namespace aex::knowledge_sources::integration
