// Scene files (docs/scene-format.md, "aex-scene/1"): the simulated workcell's workspace, objects
// with their true shapes, poses and materials, sensor overrides, faults and seed. Only the
// simulator and evaluation code read them.
//
// Parsing follows the spec exactly: unknown keys are errors, and every error names the key
// path and what was expected ("objects[1].shape.polygon: the polygon crosses itself; ...").
// Geometry is checked too: an unbounded half-space set, a polygon that crosses itself,
// objects that overlap, sink into the table or leave the workspace.
//
// Value types; thread-compatible.
#pragma once

#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "base/status.h"
#include "geometry/box.h"
#include "geometry/plane.h"
#include "geometry/polyhedron.h"
#include "geometry/pose.h"

namespace aex::drivers::sim {

using geometry::Vec2;
using geometry::Vec3;

struct Shape {
  enum class Type { kBox, kPrism, kConvex, kHalfspaces, kUnion };
  Type type = Type::kBox;
  Vec3 size = Vec3::Zero();   // box: centred in x and y, z from 0 to size.z
  std::vector<Vec2> polygon;  // prism: counter-clockwise, extruded 0..height
  double height = 0;
  std::vector<Vec3> vertices;              // convex: hull of these
  std::vector<geometry::Plane> planes;     // halfspaces: n·x <= d
  std::vector<Shape> parts;                // union
  std::vector<geometry::Pose> part_poses;  // each part's pose in the object frame
};

struct SceneObject {
  std::string id;
  bool compliant = false;
  double stiffness_n_per_m = 2000;
  double albedo = 0.8;
  Shape shape;
  geometry::Pose pose;  // object frame in the robot base frame
};

struct Fault {
  std::string sensor;  // for sensor faults
  std::string object;  // for "dislodge"
  std::string mode;    // unavailable, fails_after, dropout, timeout, dead_taxels, dislodge
  int actions = 0;
  double probability = 0;
  double fraction = 0;
  double force_n = 0;
  Vec3 shift_m = Vec3::Zero();
};

struct Scene {
  std::string name;
  std::string description;
  geometry::Box3 workspace;
  double lighting = 1.0;
  std::vector<SceneObject> objects;
  std::map<std::string, double> robot;                           // overrides
  std::map<std::string, std::map<std::string, double>> sensors;  // overrides per sensor
  std::vector<Fault> faults;
  uint64_t seed = 1;
};

// What a scene may ask for: more is refused with the limit named, so that no file can make the
// loader or the simulator run for minutes (the convex hull of a scene's points is found by brute
// force, and every ray is cast against every face).
struct SceneLimits {
  static constexpr size_t kObjects = 32;          // per scene
  static constexpr size_t kParts = 16;            // leaf shapes per object (through unions)
  static constexpr size_t kConvexVertices = 64;   // per convex shape
  static constexpr size_t kPlanes = 64;           // per halfspaces shape
  static constexpr size_t kPolygonPoints = 256;   // per prism
  static constexpr double kWorkspaceSide_m = 10;  // the workspace's longest side
};

// The sane range of a profile setting: a scene's override or the profiles file outside it is
// refused. `integer`: a count (pixels, taxels).
struct ProfileRange {
  double min = 0, max = 0;
  bool integer = false;
};

// The keys a scene may override: those of rules/sensor_profiles.json, with their sane ranges.
struct ProfileKeys {
  std::set<std::string> robot;
  std::map<std::string, std::set<std::string>> sensors;  // vision, range, force, tactile
  // By "robot.KEY" and "sensors.SENSOR.KEY".
  std::map<std::string, ProfileRange> ranges;
};

// The sane range of every profile key the simulator reads, by "robot.KEY" and
// "sensors.SENSOR.KEY".
const std::map<std::string, ProfileRange>& ProfileRanges();

// Reads the keys from a sensor profiles file; every key the simulator reads must be there, a
// number in its sane range, and no other key (but "about") may be. Errors name the key.
Result<ProfileKeys> LoadProfileKeys(const std::string& path);

// `source` names the text in messages (usually its path).
Result<Scene> ParseScene(std::string_view text, const std::string& source, const ProfileKeys& keys);
Result<Scene> LoadSceneFile(const std::string& path, const ProfileKeys& keys);

// An object's true shape in the robot frame, coplanar faces merged, the face on the table
// counted as a surface.
struct TruthObject {
  std::string id;
  geometry::Polyhedron polyhedron;
  int surfaces = 0, vertices = 0, edges = 0, parallel_pairs = 0;
  Vec3 centroid = Vec3::Zero();  // of the volume
  double volume_m3 = 0;
  bool compliant = false;
  double stiffness_n_per_m = 0;  // a compliant object's; 0 for a rigid one
  // "convex", "concave", "thin" (under kThinHeightM) or "compliant", as a report's category.
  std::string category;
};

// A thin object's height is below this (the reference's thin planar objects: keys, wrenches).
constexpr double kThinHeightM = 0.006;

// Errors name the object ("objects[2] (wrench): ...").
Result<TruthObject> GroundTruth(const SceneObject& object);

// The object as convex cells in the robot frame, each a list of outward planes (n·x <= d
// inside): what the devices cast rays against.
Result<std::vector<std::vector<geometry::Plane>>> ConvexCells(const SceneObject& object);

}  // namespace aex::drivers::sim
