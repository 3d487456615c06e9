#include "modeler/evidence_model.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "geometry/polytope.h"
#include "geometry/union_boundary.h"

namespace aex::modeler {

namespace {

using geometry::ConvexPolytope;
using geometry::Plane;

struct Cell {
  ConvexPolytope solid;
  std::vector<signed char> side;  // per plane: -1 inside, +1 beyond
};

}  // namespace

EvidenceModel BuildFromEvidence(std::span<const SensedPlane> in, const Evidence& evidence,
                                const EvidenceOptions& options) {
  EvidenceModel out;
  if (!options.model.bounds) {
    out.model.status = ModelStatus::kInsufficient;
    out.model.message = "a model from evidence needs the object's bounding box";
    return out;
  }
  // Check the planes the usual way (count, finiteness, unit normals).
  Model check = BuildByClipping(in, options.model);
  if (check.status == ModelStatus::kInsufficient || check.status == ModelStatus::kInvalid) {
    out.model = check;
    return out;
  }
  std::vector<Plane> planes;
  for (const SensedPlane& p : in) planes.push_back(*Plane::Create(p.normal, p.offset));
  const double eps = 1e-9;

  // The arrangement's cells inside the bounds.
  std::vector<Cell> cells;
  cells.push_back(
      {ConvexPolytope::FromBox(options.model.bounds->Inflated(options.model.bounds_margin_m)), {}});
  for (size_t i = 0; i < planes.size(); ++i) {
    std::vector<Cell> next;
    for (Cell& c : cells) {
      double lo = 0, hi = 0;
      for (const auto& f : c.solid.faces()) {
        for (int v : f.loop) {
          const double s = planes[i].SignedDistance(c.solid.vertices()[v]);
          lo = std::min(lo, s);
          hi = std::max(hi, s);
        }
      }
      if (hi <= eps || lo >= -eps) {
        c.side.push_back(hi <= eps ? -1 : 1);
        next.push_back(std::move(c));
        continue;
      }
      Cell inside = c, beyond = std::move(c);
      inside.solid.Clip(planes[i], static_cast<int>(i), eps);
      beyond.solid.Clip(planes[i].Flipped(), static_cast<int>(i), eps);
      inside.side.push_back(-1);
      beyond.side.push_back(1);
      for (Cell* part : {&inside, &beyond}) {
        part->solid.Compact();
        if (!part->solid.empty() && part->solid.Volume() > 1e-15) next.push_back(std::move(*part));
      }
    }
    cells = std::move(next);
  }
  out.cells = static_cast<int>(cells.size());

  // Which cells are material. A seed is a measured point put on its face's plane and taken
  // `patch_depth_m` inside it (a reading off the plane by more than that, a stray or one at an
  // edge, would sit beyond its own face and fill the cell there: random-concave-1026's U had
  // its slot filled by two of its wall's readings); it makes a cell material only when it lies
  // inside the cell's other sensed faces by `seed_margin_sigmas` of their offsets' uncertainty, and
  // at least `seed_margin_m`: a point at the edge of its face is as near the next face's plane as
  // that plane is certain and as the sensor's spot reads an edge, and would fill the cell beyond
  // it. It takes `least_seeds` of them: one reading alone can be a stray's.
  struct Seed {
    Vec3 at;
    int plane;
  };
  std::vector<Seed> seeds;
  for (size_t i = 0; i < planes.size() && i < evidence.patches.size(); ++i) {
    for (const Vec3& q : evidence.patches[i])
      seeds.push_back(
          {planes[i].Project(q) - options.patch_depth_m * planes[i].normal(), static_cast<int>(i)});
  }
  std::vector<ConvexPolytope> material;
  for (const Cell& c : cells) {
    auto contains = [&](const Vec3& x, double tolerance) {
      for (const auto& f : c.solid.faces()) {
        if (f.plane.SignedDistance(x) > tolerance) return false;
      }
      return true;
    };
    auto holds = [&](const Seed& seed) {
      for (const auto& f : c.solid.faces()) {
        const double margin = f.id >= 0 && f.id != seed.plane
                                  ? std::max(options.seed_margin_m,
                                             options.seed_margin_sigmas * in[f.id].sigma_offset_m)
                                  : 0.0;
        if (f.plane.SignedDistance(seed.at) > -margin) return false;
      }
      return true;
    };
    bool is_material =
        std::all_of(c.side.begin(), c.side.end(), [](signed char s) { return s < 0; });
    if (!is_material) {
      int held = 0;
      for (const Seed& seed : seeds) held += holds(seed);
      is_material = held >= options.least_seeds;
    }
    for (const Vec3& r : evidence.rejected_vertices)
      is_material &= !contains(r, options.vertex_match_m);
    if (is_material) material.push_back(c.solid);
  }
  out.material_cells = static_cast<int>(material.size());
  // Faces whose measured points have material in front of them: the free side of a reading (a
  // little outside its face, where the beam came through) lies in a material cell. What bounds
  // that material across from the face is a plane nobody sensed (the far wall of a slot, when
  // the material beyond it filled the cell the slot is part of).
  const auto in_material = [&](const Vec3& x) {
    return std::any_of(material.begin(), material.end(), [&](const ConvexPolytope& m) {
      return std::all_of(m.faces().begin(), m.faces().end(), [&](const auto& f) {
        return f.plane.SignedDistance(x) < -options.seed_margin_m;
      });
    });
  };
  const double reach = options.model.bounds->Size().norm();
  for (size_t i = 0; i < planes.size() && i < evidence.patches.size(); ++i) {
    BuriedFace b{static_cast<int>(i), static_cast<int>(evidence.patches[i].size())};
    b.lowest_z_m = std::numeric_limits<double>::infinity();
    double depth = 0;
    const Vec3 n = planes[i].normal();
    for (const Vec3& q : evidence.patches[i]) {
      const Vec3 on = planes[i].Project(q);
      if (!in_material(on + options.free_side_m * n)) continue;
      ++b.buried;
      b.lowest_z_m = std::min(b.lowest_z_m, on.z());
      double t = options.free_side_m;
      while (t < reach && in_material(on + t * n)) t += options.buried_step_m;
      depth += t;
    }
    if (b.buried == 0) continue;
    b.depth_m = depth / b.buried;
    out.buried.push_back(b);
  }
  if (material.empty()) {
    out.model.status = ModelStatus::kEmpty;
    out.model.message = "sensing leaves no cell of the planes' arrangement with material in it";
    return out;
  }
  Result<geometry::Polyhedron> boundary = geometry::UnionBoundary(material, 1e-9);
  if (!boundary.ok()) {
    out.model.status = ModelStatus::kInvalid;
    out.model.message = boundary.status().message();
    return out;
  }
  out.model.polyhedron = std::move(boundary).value();
  for (size_t v = 0; v < out.model.polyhedron.vertices.size(); ++v) {
    const Vec3& x = out.model.polyhedron.vertices[v];
    const bool seen =
        std::any_of(evidence.confirmed_vertices.begin(), evidence.confirmed_vertices.end(),
                    [&](const Vec3& c) { return (c - x).norm() <= options.vertex_match_m; });
    if (!seen) out.unconfirmed.push_back(static_cast<int>(v));
  }
  return out;
}

}  // namespace aex::modeler
