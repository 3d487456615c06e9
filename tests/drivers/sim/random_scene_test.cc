// The scene generator keeps its promises over many seeds (sizes, faces, angles, edges, gaps,
// the table, the scene checks, the same scene for the same seed), and the reachability truth
// names the limit that stops a face on scenes made by hand with known answers.
#include "drivers/sim/random_scene.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "drivers/sim/profiles.h"
#include "drivers/sim/reachability.h"
#include "geometry/angles.h"
#include "geometry/polygon.h"

namespace aex::drivers::sim {
namespace {

using nlohmann::json;

const std::string kProfiles = std::string(AEX_SOURCE_DIR) + "/rules/sensor_profiles.json";

ProfileKeys Keys() { return *LoadProfileKeys(kProfiles); }

Scene Generate(uint64_t seed, RandomKind kind, int objects = 0) {
  RandomSceneOptions o;
  o.seed = seed;
  o.kind = kind;
  o.objects = objects;
  Result<std::string> text = RandomSceneJson(o, Keys());
  EXPECT_TRUE(text.ok()) << text.status().ToString();
  Result<Scene> scene = ParseScene(*text, "generated", Keys());
  EXPECT_TRUE(scene.ok()) << scene.status().ToString();
  return *scene;
}

// The footprint of an object's truth (robot frame), as a convex hull on the table.
std::vector<Vec2> Footprint(const TruthObject& t) {
  std::vector<Vec2> points;
  for (const Vec3& v : t.polyhedron.vertices) points.emplace_back(v.x(), v.y());
  return geometry::ConvexHull(points);
}

double Gap(const std::vector<Vec2>& a, const std::vector<Vec2>& b) {
  double gap = 1e9;
  for (int pass = 0; pass < 2; ++pass) {
    const auto& p = pass == 0 ? a : b;
    const auto& q = pass == 0 ? b : a;
    for (const Vec2& x : p) {
      for (size_t i = 0; i < q.size(); ++i) {
        const Vec2 s = q[i], e = q[(i + 1) % q.size()];
        const double t = std::clamp((x - s).dot(e - s) / (e - s).squaredNorm(), 0.0, 1.0);
        gap = std::min(gap, (x - (s + t * (e - s))).norm());
      }
    }
  }
  return gap;
}

TEST(RandomSceneTest, TheSameSeedGivesTheSameSceneAndAnotherSeedAnother) {
  RandomSceneOptions o;
  o.seed = 42;
  const std::string a = *RandomSceneJson(o, Keys()), b = *RandomSceneJson(o, Keys());
  EXPECT_EQ(a, b);
  o.seed = 43;
  EXPECT_NE(*RandomSceneJson(o, Keys()), a);
  o.objects = 5;
  EXPECT_EQ(RandomSceneJson(o, Keys()).status().message(),
            "objects 5: expected 1 to 4 (or 0: as the seed says)");
  EXPECT_EQ(ParseRandomKind("convx").status().message(),
            "kind 'convx': expected convex, concave or mixed");
}

TEST(RandomSceneTest, GeneratedObjectsKeepThePromisesOfTheGenerator) {
  int sloped = 0, undercut = 0, close = 0, objects = 0;
  std::map<int, int> faces;
  std::set<std::string> templates;
  for (uint64_t seed = 1; seed <= 30; ++seed) {
    for (const RandomKind kind : {RandomKind::kConvex, RandomKind::kConcave}) {
      const Scene scene = Generate(seed, kind);
      ASSERT_GE(scene.objects.size(), 1u);
      ASSERT_LE(scene.objects.size(), 4u);
      std::vector<std::vector<Vec2>> feet;
      for (const SceneObject& o : scene.objects) {
        ++objects;
        const TruthObject t = *GroundTruth(o);
        // 15-120 mm along each of its own axes.
        SceneObject unmoved = o;
        unmoved.pose = geometry::Pose::Identity();
        const geometry::Box3 own = GroundTruth(unmoved)->polyhedron.Bounds();
        for (int axis = 0; axis < 3; ++axis) {
          const double extent = own.max()[axis] - own.min()[axis];
          EXPECT_GE(extent, 0.015 - 1e-6) << o.id << " seed " << seed;
          EXPECT_LE(extent, 0.120 + 1e-6) << o.id << " seed " << seed;
        }
        const geometry::Box3 b = t.polyhedron.Bounds();
        EXPECT_NEAR(b.min().z(), 0, 1e-9) << o.id;  // on the table
        for (int axis = 0; axis < 3; ++axis) {
          EXPECT_GE(b.min()[axis], scene.workspace.min()[axis] - 1e-9) << o.id << " seed " << seed;
          EXPECT_LE(b.max()[axis], scene.workspace.max()[axis] + 1e-9) << o.id << " seed " << seed;
        }
        const geometry::Polyhedron& p = t.polyhedron;
        for (const geometry::Edge& e : p.Edges()) {
          EXPECT_GE((p.vertices[e.vertices[0]] - p.vertices[e.vertices[1]]).norm(), 0.010 - 1e-9)
              << o.id << " seed " << seed;
          const double angle = geometry::Degrees(
              std::acos(p.planes[e.planes[0]].normal().dot(p.planes[e.planes[1]].normal())));
          EXPECT_GE(angle, 25 - 1e-6) << o.id << " seed " << seed;
          EXPECT_LE(angle, 155 + 1e-6) << o.id << " seed " << seed;
        }
        if (kind == RandomKind::kConvex) {
          EXPECT_GE(t.surfaces, 5);
          EXPECT_LE(t.surfaces, 20);
          ++faces[t.surfaces];
        } else {
          // Concave: some vertex lies in front of some face's plane.
          templates.insert(o.id.substr(o.id.find('-') + 1));
          bool concave = false;
          for (int plane : p.SurfacePlanes()) {
            for (const Vec3& v : p.vertices)
              concave = concave || p.planes[plane].SignedDistance(v) > 1e-3;
          }
          EXPECT_TRUE(concave) << o.id << " seed " << seed;
        }
        for (int plane : p.SurfacePlanes()) {
          const double z = p.planes[plane].normal().z();
          sloped += z > 0.2 && z < 0.95;
          undercut += z < -0.2 && z > -0.99;
        }
        const std::vector<Vec2> foot = Footprint(t);
        for (const auto& other : feet) {
          const double gap = Gap(foot, other);
          EXPECT_GE(gap, 0.010 - 1e-6) << "seed " << seed;
          close += gap < 0.020;
        }
        feet.push_back(foot);
      }
    }
  }
  EXPECT_GT(objects, 100);
  EXPECT_GT(sloped, 50);
  EXPECT_GT(undercut, 10);
  EXPECT_GT(close, 5);
  EXPECT_GT(faces.size(), 10u);  // many face counts, from few to many
  EXPECT_GE(faces.begin()->first, 5);
  EXPECT_GE(faces.rbegin()->first, 15);
  EXPECT_EQ(templates, (std::set<std::string>{"L", "T", "U", "notch", "step", "wedge-on-block"}));
}

std::vector<ObjectReach> ReachOf(const std::string& objects, const std::string& robot = "{}") {
  const std::string text = R"({"format": "aex-scene/1", "name": "hand-made",
    "workspace": {"min": [0, 0, 0], "max": [0.305, 0.305, 0.2]}, "robot": )" +
                           robot + R"(, "objects": )" + objects + "}";
  Result<Scene> scene = ParseScene(text, "hand-made", Keys());
  EXPECT_TRUE(scene.ok()) << scene.status().ToString();
  Result<Profiles> profiles = Profiles::Load(kProfiles, *scene);
  Result<std::vector<ObjectReach>> r = Reachability(*scene, *profiles);
  EXPECT_TRUE(r.ok()) << r.status().ToString();
  return *r;
}

const FaceReach* FaceWithNormal(const ObjectReach& o, const Vec3& n) {
  for (const FaceReach& f : o.faces) {
    if (f.normal.dot(n.normalized()) > 0.999) return &f;
  }
  return nullptr;
}

TEST(ReachabilityTest, ABoxOnTheTableIsReachableButForItsBottom) {
  const auto r = ReachOf(R"([{"id": "box", "shape": {"type": "box", "size": [0.05, 0.04, 0.03]},
      "pose": {"position": [0.15, 0.15, 0], "rpy_deg": [0, 0, 0]}}])");
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].faces.size(), 6u);
  EXPECT_EQ(r[0].reachable, 5);
  EXPECT_EQ(FaceWithNormal(r[0], -Vec3::UnitZ())->limit, "it rests on the table");
  EXPECT_EQ(FaceWithNormal(r[0], Vec3::UnitZ())->sensor, "range");
  EXPECT_EQ(FaceWithNormal(r[0], Vec3::UnitX())->sensor, "range");
}

TEST(ReachabilityTest, AFaceUndercutBeyondTheIncidenceAndTiltLimitsIsNamed) {
  // A face 60 degrees below the horizon: the laser looks down at least 30 degrees, so it meets
  // the face at 90 degrees or more; the pad would tilt 150 degrees.
  const double e = geometry::Radians(-60);
  const std::string plane = "[" + std::to_string(std::cos(e)) + ", 0, " +
                            std::to_string(std::sin(e)) + ", " +
                            std::to_string(std::cos(e) * 0.02 + std::sin(e) * 0.01) + "]";
  const auto r = ReachOf(R"([{"id": "undercut", "shape": {"type": "halfspaces", "planes": [
      [1, 0, 0, 0.03], [-1, 0, 0, 0.03], [0, 1, 0, 0.03], [0, -1, 0, 0.03], [0, 0, 1, 0.05],
      [0, 0, -1, 0], )" + plane +
                         R"(]}, "pose": {"position": [0.15, 0.15, 0], "rpy_deg": [0, 0, 0]}}])");
  const FaceReach* f = FaceWithNormal(r[0], Vec3(std::cos(e), 0, std::sin(e)));
  ASSERT_NE(f, nullptr);
  EXPECT_FALSE(f->reachable);
  EXPECT_EQ(f->limit.rfind("incidence: the laser meets it at 90.0 deg at best, over its 70.0 deg "
                           "limit by 20.0 deg",
                           0),
            0u)
      << f->limit;
}

TEST(ReachabilityTest, AFaceBehindATallerNeighbourIsOccludedAndAFarOneOutOfReach) {
  // A low box 10 mm from a tower: its face toward the tower cannot be seen past it.
  const auto r = ReachOf(R"([
      {"id": "low", "shape": {"type": "box", "size": [0.04, 0.04, 0.02]},
       "pose": {"position": [0.10, 0.15, 0], "rpy_deg": [0, 0, 0]}},
      {"id": "tower", "shape": {"type": "box", "size": [0.04, 0.12, 0.12]},
       "pose": {"position": [0.15, 0.15, 0], "rpy_deg": [0, 0, 0]}}])");
  const FaceReach* toward = FaceWithNormal(r[0], Vec3::UnitX());
  ASSERT_NE(toward, nullptr);
  EXPECT_FALSE(toward->reachable);
  EXPECT_EQ(toward->limit, "occluded: every beam that could measure it meets object tower first");
  EXPECT_TRUE(FaceWithNormal(r[0], -Vec3::UnitX())->reachable);
  // With the arm's reach cut to 0.6 m the far side of a box in the far corner is out of it.
  const auto far = ReachOf(R"([{"id": "far", "shape": {"type": "box", "size": [0.04, 0.04, 0.03]},
      "pose": {"position": [0.27, 0.27, 0], "rpy_deg": [0, 0, 0]}}])",
                           R"({"reach_max_m": 0.6})");
  const FaceReach* side = FaceWithNormal(far[0], Vec3::UnitX());
  EXPECT_FALSE(side->reachable);
  EXPECT_EQ(side->limit.rfind("reach: the sensor would be ", 0), 0u) << side->limit;
  EXPECT_NE(side->limit.find("outside the arm's reach of 350 mm to 600 mm"), std::string::npos)
      << side->limit;
}

}  // namespace
}  // namespace aex::drivers::sim
