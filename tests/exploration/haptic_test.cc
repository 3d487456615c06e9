// The haptic edges of the reference's experiments 1-3 through the engine: the faces the pad
// traced, their corners and the angles between consecutive edges against the truth's (the
// reference's were within 5 deg; #12 aims at 3).
#include <gtest/gtest.h>

#include <cmath>

#include "drivers/sim/profiles.h"
#include "drivers/sim/scene.h"
#include "explore.h"
#include "geometry/angles.h"

namespace aex::exploration {
namespace {

using namespace aex::blackboard;
using geometry::Vec3;
using testing::Explore;
using testing::Explored;
using testing::Scene;

struct Traced {
  int faces = 0, corners = 0;
  double worst_angle_deg = 0, worst_corner_mm = 0;
  // The adjacent-surface mechanism: edges whose neighbour a surface held when they were
  // traced, and hypotheses by how they ended (none may be left pending).
  int neighbours_known = 0, hypotheses = 0, pending = 0;
};

// Every face of the scene's one object that the pad traced: each traced corner against the
// nearest corner of the true face (the one whose plane is nearest the surface's), and the angle
// between the two edges meeting there against the true face's angle at it.
Traced CompareWithTruth(const Explored& run, const std::string& scene_file) {
  Traced out;
  auto keys = drivers::sim::LoadProfileKeys(testing::kSource + "/rules/sensor_profiles.json");
  auto scene = drivers::sim::LoadSceneFile(testing::kSource + "/scenes/" + scene_file, *keys);
  EXPECT_TRUE(scene.ok());
  if (!scene.ok()) return out;
  const drivers::sim::TruthObject truth = *drivers::sim::GroundTruth(scene->objects[0]);
  const geometry::Polyhedron& p = truth.polyhedron;
  Snapshot s = run.engine->snapshot();
  for (EntityId surface : s->EntitiesOfKind(EntityKind::kSurface)) {
    std::vector<geometry::Segment3> edges;
    for (EntityId e : s->Children(surface, EntityKind::kEdge)) {
      const Descriptor* d = s->Current(e, "edge.pose");
      if (d != nullptr && d->provenance.sensor == "tactile")
        edges.push_back(std::get<geometry::Segment3>(d->value));
    }
    if (edges.size() < 3) continue;
    ++out.faces;
    if (const Descriptor* adjacent = s->Current(surface, "surface.adjacent"))
      out.neighbours_known +=
          static_cast<int>(std::get<std::vector<EntityId>>(adjacent->value).size());
    for (EntityId e : s->Children(surface, EntityKind::kEdge)) {
      const std::vector<const Descriptor*> h = s->History(e, "edge.adjacent_plane");
      if (h.empty()) continue;
      ++out.hypotheses;
      out.pending += h.back()->status == DescriptorStatus::kHypothesized;
    }
    const Vec3 n = std::get<geometry::Plane>(s->Current(surface, "surface.plane")->value).normal();
    const geometry::PolyFace* face = nullptr;
    for (const geometry::PolyFace& f : p.faces) {
      if (face == nullptr ||
          p.planes[f.plane].normal().dot(n) > p.planes[face->plane].normal().dot(n))
        face = &f;
    }
    const std::vector<int>& loop = face->loop;
    for (size_t i = 0; i < edges.size(); ++i) {
      const geometry::Segment3& a = edges[i];
      const geometry::Segment3& b = edges[(i + 1) % edges.size()];
      size_t k = 0;  // the true corner nearest the traced one (where a ends and b starts)
      for (size_t j = 1; j < loop.size(); ++j) {
        if ((p.vertices[loop[j]] - a.b).norm() < (p.vertices[loop[k]] - a.b).norm()) k = j;
      }
      const Vec3& c = p.vertices[loop[k]];
      const Vec3& before = p.vertices[loop[(k + loop.size() - 1) % loop.size()]];
      const Vec3& after = p.vertices[loop[(k + 1) % loop.size()]];
      const double truth_deg = geometry::Degrees(std::acos(
          std::clamp((before - c).normalized().dot((after - c).normalized()), -1.0, 1.0)));
      const double traced_deg = geometry::Degrees(
          std::acos(std::clamp((a.a - a.b).normalized().dot((b.b - b.a).normalized()), -1.0, 1.0)));
      ++out.corners;
      out.worst_angle_deg = std::max(out.worst_angle_deg, std::abs(traced_deg - truth_deg));
      out.worst_corner_mm = std::max(out.worst_corner_mm, (c - a.b).norm() * 1000);
    }
  }
  return out;
}

TEST(HapticEdgesTest, TheTracedFacesOfExperimentsOneToThreeHaveTheirCornersAndAngles) {
  struct Case {
    std::string scene;
    int faces, corners;
  };
  // Experiment 1's top (4 corners); 2's two roof faces, sloped (4 each); 3's top, a 7-gon with
  // corners of 80 to 120 deg.
  for (const Case& c : {Case{"experiment-1.json", 1, 4}, Case{"experiment-2.json", 2, 8},
                        Case{"experiment-3.json", 1, 7}}) {
    aex::testing::TempDir dir;
    const Explored run = Explore(Scene(c.scene), dir);
    ASSERT_TRUE(run.report.is_object()) << c.scene;
    const Traced t = CompareWithTruth(run, c.scene);
    EXPECT_EQ(t.faces, c.faces) << c.scene;
    EXPECT_EQ(t.corners, c.corners) << c.scene;
    EXPECT_LT(t.worst_angle_deg, 3.0) << c.scene;
    EXPECT_LT(t.worst_corner_mm, 2.0) << c.scene;
    // Every traced edge has its neighbour known or hypothesized, and the exploration settled
    // every hypothesis before it stopped.
    EXPECT_EQ(t.neighbours_known + t.hypotheses, t.corners) << c.scene;
    EXPECT_EQ(t.pending, 0) << c.scene;
    std::printf(
        "%s: %d faces traced, %d corners, angles within %.1f deg, corners within %.1f mm; "
        "%d neighbours known, %d hypothesized and settled\n",
        c.scene.c_str(), t.faces, t.corners, t.worst_angle_deg, t.worst_corner_mm,
        t.neighbours_known, t.hypotheses);
  }
}

}  // namespace
}  // namespace aex::exploration
