// The haptic edges of the reference's experiments 1-3 through the engine: the faces the pad
// traced, their corners and the angles between consecutive edges against the truth's (the
// reference's were within 5 deg; #12 aims at 3).
#include <gtest/gtest.h>

#include "explore.h"

namespace aex::exploration {
namespace {

using namespace aex::blackboard;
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

// The faces the pad traced on the scene's one object: the report's comparison of each traced
// corner with the nearest corner of the true face (the one whose plane is nearest the surface's)
// and of the angle between the two edges meeting there with the true face's angle at it; and
// from the blackboard, what became of the neighbour across each traced edge.
Traced Compare(const Explored& run) {
  Traced out;
  const nlohmann::json& o = run.report["objects"][0];
  out.faces = static_cast<int>(o["haptic_faces"].size());
  out.corners = static_cast<int>(o["features"]["haptic_edge_angles_deg"].size());
  EXPECT_EQ(o["truth"]["features"]["haptic_edge_angles_deg"].size(), out.corners);
  const nlohmann::json& e = o["truth"]["errors"];
  out.worst_angle_deg = e.value("haptic_angle_deg_max", 180.0);
  out.worst_corner_mm = e.value("haptic_corner_mm_max", 1e3);
  Snapshot s = run.engine->snapshot();
  for (EntityId surface : s->EntitiesOfKind(EntityKind::kSurface)) {
    if (const Descriptor* adjacent = s->Current(surface, "surface.adjacent"))
      out.neighbours_known +=
          static_cast<int>(std::get<std::vector<EntityId>>(adjacent->value).size());
    for (EntityId edge : s->Children(surface, EntityKind::kEdge)) {
      const std::vector<const Descriptor*> h = s->History(edge, "edge.adjacent_plane");
      if (h.empty()) continue;
      ++out.hypotheses;
      out.pending += h.back()->status == DescriptorStatus::kHypothesized;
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
    const Traced t = Compare(run);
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
