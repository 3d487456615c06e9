// Which faces of a scene's objects the arm and its sensors can measure at all: ground truth
// for judging an exploration (evaluation code and `aexd sim random` only; knowledge sources
// never see it).
//
// A face counts as reachable when the laser can measure a point of it: some point inset from
// its edges, seen along a beam that tilts at most the wrist's limit from straight down, meets
// the face within the laser's incidence limit, has the sensor (at its standoff plus half its
// measuring range) inside the arm's reach shell and outside every object, and reaches the
// point before anything else; or when the pad can be pressed on it squarely (the tool along
// the face's inward normal within the tilt limit, within reach). Otherwise the limit that
// stops it is named, with by how much: the table under it, the incidence or tilt, the reach,
// or what is in the way.
#pragma once

#include <string>
#include <vector>

#include "base/status.h"
#include "drivers/sim/profiles.h"
#include "drivers/sim/scene.h"

namespace aex::drivers::sim {

struct FaceReach {
  int plane = -1;  // index into the object's true polyhedron's planes
  Vec3 normal = Vec3::UnitZ();
  double area_m2 = 0;
  bool reachable = false;
  std::string sensor;  // "range" or "tactile" when reachable
  std::string limit;   // why it is not ("" when it is)
};

struct ObjectReach {
  std::string id;
  std::vector<FaceReach> faces;  // one per surface of the true polyhedron
  int reachable = 0;
};

// Errors: an object whose shape cannot be built.
Result<std::vector<ObjectReach>> Reachability(const Scene& scene, const Profiles& profiles);

}  // namespace aex::drivers::sim
