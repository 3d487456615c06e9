// The report of an exploration session (docs/report-format.md, aex-report/1), built from the
// blackboard alone — so it can be rebuilt from a database at any time (`aexd report --db`) —
// and, when a Truth is given (a simulated cell), with each object compared to the scene
// object it is. A report from a real cell has no truth section.
//
// Pure function of its arguments; safe from any thread on a snapshot.
#pragma once

#include <string>

#include "base/status.h"
#include "blackboard/state.h"
#include "exploration/truth.h"
#include "geometry/polyhedron.h"

namespace aex::exploration {

// `session`: 0 for the newest. The stop reason, mode, degraded sensors and reloads are those
// the last Engine::Stop of the session recorded ("running" as the stop reason when none has).
// Errors: a database without that session.
Result<std::string> BuildReport(const blackboard::State& state, blackboard::SessionId session,
                                const Truth* truth);

// A stored model (the JSON text of an object.model descriptor) as a polyhedron. Errors: text
// that is not such a model.
Result<geometry::Polyhedron> ModelPolyhedron(const std::string& model_json);

// The object's current model (object.model) as a polyhedron, for pictures and meshes. Errors:
// no such object, an object without a model yet.
Result<geometry::Polyhedron> StoredModel(const blackboard::State& state,
                                         blackboard::EntityId object);

}  // namespace aex::exploration
