// World: the simulated cell's geometry as the devices see it — the table and every object as
// convex cells in the robot frame — with ray casting, and the objects' current placement
// (an object pushed past its dislodge threshold moves). Ground truth lives here and in
// evaluation code only; knowledge sources never see it.
//
// Not thread-safe: the devices of one simulated cell share it from the exploration thread.
#pragma once

#include <optional>
#include <random>
#include <string>
#include <vector>

#include "drivers/sim/scene.h"
#include "geometry/ray.h"

namespace aex::drivers::sim {

struct Hit {
  double t = 0;  // along the ray
  Vec3 point = Vec3::Zero();
  Vec3 normal = Vec3::UnitZ();   // outward normal of the face hit
  int object = -1;               // index into the scene's objects; -1 for the table
  double edge_distance_m = 1e9;  // how far the point is from the face's nearest edge
};

class World {
 public:
  // Errors: an object whose shape cannot be built (see ConvexCells).
  static Result<World> Create(const Scene& scene);

  const Scene& scene() const { return scene_; }
  double table_z() const { return scene_.workspace.min().z(); }

  // The nearest surface the ray meets within max_t, objects and table alike. With `only`,
  // just those objects (and the table) are tried: a caller that knows which objects a ray
  // can meet (the camera, from their image footprints) saves the others.
  std::optional<Hit> Cast(const geometry::Ray& ray, double max_t,
                          const std::vector<int>* only = nullptr) const;
  size_t object_count() const { return objects_.size(); }
  // The object's bounding box where it is now.
  geometry::Box3 ObjectBounds(int object) const;
  // True when `x` is inside some object (within `margin` of it counts).
  bool InsideObject(const Vec3& x, double margin, int* object = nullptr) const;
  // Signed distance below the top of the material along -z at (x, y): how deep a point at
  // height z is inside the first object under it; 0 when it is above everything.
  double Depth(const Vec3& x, int* object = nullptr) const;

  // Moves an object by `shift` (a dislodge).
  void Shift(int object, const Vec3& shift);
  Vec3 offset(int object) const { return offsets_[object]; }

  // A random stream per device, from the scene's seed: the same scene and seed give the same
  // readings, whatever order the devices are used in.
  std::mt19937_64 Stream(const std::string& device) const;

 private:
  struct Cell {
    std::vector<geometry::Plane> planes;
    geometry::Box3 bounds;
  };
  struct Object {
    std::vector<Cell> cells;
    geometry::Box3 bounds;
  };
  bool CastCell(const Cell& cell, const Vec3& shift, const geometry::Ray& ray, double max_t,
                Hit* hit) const;

  Scene scene_;
  std::vector<Object> objects_;
  std::vector<Vec3> offsets_;
};

}  // namespace aex::drivers::sim
