// The data integration of reference section 3.4, run for one object as one action
// ("integration.fuse", sensor "none") on the blackboard:
//  1. fuse the object's surface estimates: estimates of the same plane (within their
//     uncertainty) become one surface with a weighted estimate that supersedes the old ones;
//     a surface with a verified estimate survives a merge, and only then is the result
//     verified — hypotheses stay hypotheses until something verifies them;
//  2. re-run the half-space modeler on the fused planes, inside the object's bounding box,
//     and post the model (object.model) when it changed;
//     When sensing touched material outside that model, or rejected one of its vertices, the
//     object is concave: the model is rebuilt from the planes' arrangement with the points measured
//     on each surface (surface.points) as evidence (modeler/evidence_model.h);
//  3. set the object's category (object.category): compliant from the force mechanism's
//     stiffness, thin when the object is too low for a solid model, concave when sensing
//     contradicts the convex model, convex otherwise (unknown without a model);
//  4. post what should be verified next: a hypothesized vertex.location for each model vertex
//     that no sensing has confirmed, and the list of pending checks (object.verification):
//     those vertices, the hypothesized surfaces, and the model's faces that no sensor measured
//     (the bounding box closes the model there), then those measured once, then the parts of
//     measured faces that no measurement came near (integration/coverage.h), each kind largest
//     first, each with its reason and its centre, normal and corners to aim at;
//  5. when what sensing found contradicts the model (points outside a measured face or the
//     object's box, a vertex absent) after a contact with the object, post the doubt that it
//     moved (object.pose_doubt, integration/pose_doubt.h).
// Each change is an event, so a client watching the blackboard sees the model improve.
//
// It reads the blackboard only (no sensor); thread-compatible (run it from the exploration
// thread).
#pragma once

#include <string>

#include "base/status.h"
#include "blackboard/blackboard.h"
#include "knowledge_sources/integration/coverage.h"
#include "modeler/fusion.h"
#include "modeler/halfspace_modeler.h"

namespace aex::knowledge_sources::integration {

inline constexpr const char* kName = "integration.fuse";

struct Options {
  modeler::FusionOptions fusion;
  // Vertices merge within 1.5 sigmas of the posted planes' uncertainty, not the modeler's 3
  // (right for sigmas that are the noise's own): the sigmas the sources post carry the
  // calibration's limits besides, which shift all of a view's readings alike, and at 3 the
  // model of a generated object merged corners 10-12 mm apart into one (build/bin/generality
  // --kind convex --noise-seeds 3: 74 -> 76 % exact at 2, held out 71 -> 76 %). At 2 a plane
  // measured by a narrow patch, its normal posted 0.9 deg uncertain, still merged a corner
  // 10.6 mm from the next where the plane runs nearly along their edge (random-convex-1049; the
  // truth's shortest edge is 10.8 mm): at 1.5, 91 -> 92 % exact, held out (--first-seed 5000,
  // both kinds) 89 -> 90 %, concave unchanged, no object with a cluster of vertices more.
  modeler::ModelOptions model = [] {
    modeler::ModelOptions o;
    o.merge_sigmas = 1.5;
    return o;
  }();
  // Used for a plane posted without a covariance.
  double default_sigma_normal_rad = 1.0 * 3.14159265358979 / 180.0;
  double default_sigma_offset_m = 0.001;
  // Lower than this, a solid model cannot be resolved (a key, a wrench): thin.
  double thin_height_m = 0.006;
  // Softer than this (N/m) is compliant.
  double compliant_below_n_per_m = 20000.0;
  // A sensed vertex within this distance of a model vertex confirms (or rejects) it.
  double vertex_match_m = 0.004;
  // Points measured farther than this outside the object's box across the table contradict it.
  double outside_box_m = 0.004;
  // A face of the model smaller than this is not asked to be verified (a sliver the box cuts).
  double least_face_m2 = 25e-6;
  // A reading this near a surface's plane lies on it, within the laser's noise (0.05 mm, up to
  // 0.25 mm at grazing incidence) and its mount's calibration (0.3 mm, 0.5 deg: two poses of the
  // beam read one face up to 0.4 mm apart, random-convex-1021 o3's corner): how a surface
  // measured once is found to be explained by verified ones.
  double explained_m = 0.0006;
  // How much of a measured face no measurement may have come near before that part is asked
  // to be verified.
  CoverageOptions coverage;
  // A surface with material in front of this many of its measured points, and of half of
  // them, asks for the face across from it, looked for this far in front of it at most.
  int least_buried_points = 5;
  double across_gap_m = 0.015;
};

struct Outcome {
  blackboard::ActionId action = 0;
  int estimates = 0;  // live plane estimates before
  int surfaces = 0;   // distinct surfaces after fusion
  int merged = 0;     // estimates folded into another surface
  modeler::ModelStatus model_status = modeler::ModelStatus::kInsufficient;
  std::string model_message;
  bool model_posted = false;
  bool concave_evidence = false;  // sensing contradicts the convex model of the planes
  bool concave_model = false;     // so the model was rebuilt from evidence
  std::string category;           // "convex", "concave", "thin", "compliant", "unknown"
  int vertices = 0;               // of the model
  int unconfirmed = 0;            // model vertices awaiting verification
  int requests_posted = 0;        // new vertex hypotheses this run
  bool pose_doubt = false;        // a contradiction after a contact: object.pose_doubt posted
};

// The integration of `object` on `state`, into `batch` (which the caller commits as one
// action of kName, sensor "none"). A target that is not an object fails the batch
// (kTargetGone).
Outcome Integrate(const blackboard::State& state, blackboard::EntityId object,
                  const Options& options, blackboard::ActionBatch* batch);

// Integrate as one action of its own on `bb`. Errors: `object` is not an object on the
// blackboard; the blackboard refuses the commit (the action is then committed as failed,
// kRefused, never left running).
Result<Outcome> IntegrateObject(blackboard::Blackboard& bb, blackboard::SessionId session,
                                blackboard::EntityId object, const Options& options = {});

}  // namespace aex::knowledge_sources::integration
