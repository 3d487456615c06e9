#include "modeler/halfspace_modeler.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <random>

#include "geometry/angles.h"
#include "geometry/polygon.h"
#include "modeler/features.h"
#include "shapes.h"

namespace aex::modeler {
namespace {

using namespace aex::modeler::testing;

struct Counts {
  int surfaces, vertices, edges, parallel_pairs;
};

// Checks the counts; returns whether the parallel pairs matched too (noise can tip a pair of
// parallel faces past the 2 deg of the report's definition).
bool ExpectCounts(const Model& m, const Counts& want, const char* what, bool exact = true) {
  EXPECT_TRUE(m.ok()) << what << ": " << m.message;
  if (!m.ok()) return false;
  const Features f = ComputeFeatures(m.polyhedron);
  EXPECT_EQ(f.surfaces, want.surfaces) << what;
  EXPECT_EQ(f.vertices, want.vertices) << what;
  EXPECT_EQ(f.edges, want.edges) << what;
  if (exact) {
    EXPECT_EQ(f.parallel_pairs, want.parallel_pairs) << what;
  }
  EXPECT_TRUE(m.polyhedron.IsClosed()) << what;
  EXPECT_EQ(m.polyhedron.EulerCharacteristic(), 2) << what;
  EXPECT_TRUE(m.polyhedron.SurfacesWithFewerThanTwoNeighbours().empty()) << what;
  EXPECT_GT(f.volume_m3, 0.0) << what;
  return f.parallel_pairs == want.parallel_pairs;
}

// Both methods, the same counts.
void ExpectBoth(const std::vector<geometry::Plane>& planes, const Counts& want, const char* what) {
  const auto in = ExactPlanes(planes);
  ExpectCounts(BuildByClipping(in), want, what);
  ExpectCounts(BuildByTripleIntersection(in), want, what);
}

TEST(HalfspaceModelerTest, ExactCountsOfTheReferenceShapes) {
  ExpectBoth(Box({0, 0, 0}, {0.04, 0.03, 0.02}), {6, 8, 12, 3}, "box");
  ExpectBoth(Wedge(), {5, 6, 9, 1}, "wedge");
  ExpectBoth(Frustum(), {6, 8, 12, 1}, "frustum of a pyramid");
  ExpectBoth(Pyramid(), {5, 5, 8, 0}, "square pyramid");
  ExpectBoth(Experiment1Block(), {8, 10, 16, 0}, "experiment 1 block");
}

// Checks the counts of a union and that its boundary is a closed solid.
void ExpectUnion(const std::vector<std::vector<geometry::Plane>>& cells, const Counts& want,
                 double volume, const char* what) {
  std::vector<std::vector<SensedPlane>> in;
  for (const auto& c : cells) in.push_back(ExactPlanes(c));
  Model m = BuildUnion(in);
  ASSERT_TRUE(m.ok()) << what << ": " << m.message;
  const Features f = ComputeFeatures(m.polyhedron);
  EXPECT_EQ(f.surfaces, want.surfaces) << what;
  EXPECT_EQ(f.vertices, want.vertices) << what;
  EXPECT_EQ(f.edges, want.edges) << what;
  EXPECT_EQ(f.parallel_pairs, want.parallel_pairs) << what;
  EXPECT_TRUE(m.polyhedron.IsClosed()) << what;
  EXPECT_EQ(m.polyhedron.EulerPoincare(), 2) << what;
  EXPECT_NEAR(f.volume_m3, volume, 1e-12) << what;
}

TEST(HalfspaceModelerTest, ConcaveObjectsAsUnionsOfConvexCells) {
  // Wedge ∪ Block: block 80 x 40 x 20 mm, wedge triangle 40 x 30 mm over 40 mm.
  ExpectUnion(WedgeOnBlock(), {8, 14, 21, 5}, 0.08 * 0.04 * 0.02 + 0.5 * 0.04 * 0.03 * 0.04,
              "wedge on block");
  const double area = geometry::Polygon2(Experiment3Outline()).Area();
  ExpectUnion(Experiment3Cells(), {9, 14, 21, 4}, area * 0.03, "experiment 3 object");
  // Two boxes side by side, flush: one box.
  ExpectUnion({Box({0, 0, 0}, {0.02, 0.02, 0.02}), Box({0.02, 0, 0}, {0.05, 0.02, 0.02})},
              {6, 8, 12, 3}, 0.05 * 0.02 * 0.02, "flush boxes");
  // Overlapping boxes in an L: 8 surfaces (an L prism), 12 vertices, 18 edges.
  ExpectUnion(EllOfTwoBoxes(), {8, 12, 18, 7}, (0.04 * 0.02 + 0.02 * 0.03) * 0.02,
              "L of two boxes");
}

TEST(HalfspaceModelerTest, BoxVolumeAdjacencyAndQueries) {
  Model m = BuildByClipping(ExactPlanes(Box({0, 0, 0}, {0.04, 0.03, 0.02})));
  ASSERT_TRUE(m.ok());
  EXPECT_NEAR(ComputeFeatures(m.polyhedron).volume_m3, 0.04 * 0.03 * 0.02, 1e-15);
  // Figure 3.4: each face of a block is adjacent to the four faces around it.
  const auto adjacency = m.polyhedron.Adjacency();
  EXPECT_EQ(adjacency[5], (std::vector<int>{0, 1, 2, 3}));  // top
  EXPECT_EQ(adjacency[0], (std::vector<int>{2, 3, 4, 5}));  // -x side
  EXPECT_NEAR(AngleBetweenSurfacesDeg(m.polyhedron, 0, 5), 90.0, 1e-9);
  EXPECT_NEAR(AngleBetweenSurfacesDeg(m.polyhedron, 0, 1), 180.0, 1e-9);
  EXPECT_NEAR(DistanceBetweenSurfaces(m.polyhedron, 0, 1), 0.04, 1e-12);
  EXPECT_NEAR(DistanceBetweenSurfaces(m.polyhedron, 4, 5), 0.02, 1e-12);
  EXPECT_EQ(DistanceBetweenSurfaces(m.polyhedron, 0, 5), 0.0);
  // Faces run counter-clockwise seen from outside: the loop's Newell normal is the plane's.
  for (const PolyFace& f : m.polyhedron.faces) {
    std::vector<Vec3> pts;
    for (int v : f.loop) pts.push_back(m.polyhedron.vertices[v]);
    EXPECT_GT(geometry::NewellNormal(pts).dot(m.polyhedron.planes[f.plane].normal()), 0.0);
  }
}

// Matches each vertex of `a` to one of `b` within `tol`; true when the sets are the same.
bool SameVertexSet(const std::vector<Vec3>& a, const std::vector<Vec3>& b, double tol) {
  if (a.size() != b.size()) return false;
  std::vector<char> taken(b.size(), 0);
  for (const Vec3& v : a) {
    bool found = false;
    for (size_t j = 0; j < b.size() && !found; ++j) {
      if (!taken[j] && (v - b[j]).norm() <= tol) taken[j] = found = true;
    }
    if (!found) return false;
  }
  return true;
}

TEST(HalfspaceModelerTest, BothMethodsAgreeOnRandomConvexSolids) {
  std::mt19937 rng(11);
  std::normal_distribution<double> gauss(0.0, 1.0);
  int compared = 0;
  for (int trial = 0; trial < 200; ++trial) {
    // Planes tangent to a sphere of radius 3 cm at random points, plus the table.
    std::vector<geometry::Plane> planes = {P({0, 0, -1}, 0.0)};
    const int n = 4 + trial % 12;
    for (int i = 0; i < n; ++i) {
      const Vec3 dir = Vec3(gauss(rng), gauss(rng), gauss(rng)).normalized();
      planes.push_back(P(dir, 0.03 + dir.dot(Vec3(0, 0, 0.02))));
    }
    const auto in = ExactPlanes(planes);
    Model clip = BuildByClipping(in);
    Model triple = BuildByTripleIntersection(in);
    if (clip.status == ModelStatus::kUnbounded) {
      EXPECT_EQ(triple.status, ModelStatus::kUnbounded) << "trial " << trial;
      continue;
    }
    ASSERT_TRUE(clip.ok()) << clip.message;
    ASSERT_TRUE(triple.ok()) << "trial " << trial << ": " << triple.message;
    EXPECT_TRUE(SameVertexSet(clip.polyhedron.vertices, triple.polyhedron.vertices, 1e-9))
        << "trial " << trial;
    EXPECT_EQ(clip.redundant_planes, triple.redundant_planes) << "trial " << trial;
    const Features a = ComputeFeatures(clip.polyhedron), b = ComputeFeatures(triple.polyhedron);
    EXPECT_EQ(a.edges, b.edges);
    EXPECT_NEAR(a.volume_m3, b.volume_m3, 1e-15);
    ++compared;
  }
  EXPECT_GT(compared, 150);
}

struct NoisyCase {
  const char* name;
  std::vector<geometry::Plane> planes;
  Counts counts;
};

// Shapes whose faces are all larger than 20 mm.
std::vector<NoisyCase> LargeFacedShapes() {
  return {{"box", Box({0, 0, 0}, {0.05, 0.04, 0.03}), {6, 8, 12, 3}},
          {"frustum", Frustum(0.08, 0.04, 0.02), {6, 8, 12, 1}},
          {"pyramid", Pyramid(), {5, 5, 8, 0}},
          {"experiment 1 block", Experiment1Block(), {8, 10, 16, 0}}};
}

struct NoiseResult {
  double rms_m = 0;
  int parallel_ok = 0, models = 0;
};

// Measures each face of `c` 50 times with the given noise (tilt about the face's centre, and
// a shift along its normal), builds both models and compares their vertices with the truth.
NoiseResult RunNoisy(const NoisyCase& c, bool gaussian, double tilt_rad, double shift_m,
                     std::mt19937& rng) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const Model exact = BuildByClipping(ExactPlanes(c.planes));
  EXPECT_TRUE(exact.ok());
  std::vector<Vec3> centre(c.planes.size(), Vec3::Zero());
  for (const PolyFace& f : exact.polyhedron.faces) {
    for (int v : f.loop) centre[f.plane] += exact.polyhedron.vertices[v] / f.loop.size();
  }
  // The modeler is told the sensor's accuracy: the sigmas, or the bounds of bounded noise.
  const double sigma_n = tilt_rad;
  const double sigma_d = shift_m;
  NoiseResult r;
  double sum_sq = 0;
  int count = 0;
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<SensedPlane> noisy;
    for (size_t i = 0; i < c.planes.size(); ++i) {
      const Vec3& n0 = c.planes[i].normal();
      Vec3 dir = Vec3(gauss(rng), gauss(rng), gauss(rng));
      dir = (dir - dir.dot(n0) * n0).normalized();
      const double tilt = gaussian ? tilt_rad * std::hypot(gauss(rng), gauss(rng)) / std::sqrt(2.0)
                                   : tilt_rad * std::sqrt(uniform(rng));
      const double shift = gaussian ? shift_m * gauss(rng) : shift_m * (2 * uniform(rng) - 1);
      const Vec3 n = (n0 + std::tan(tilt) * dir).normalized();
      noisy.push_back({n, n.dot(centre[i] + shift * n0), sigma_n, sigma_d});
    }
    for (const Model& m : {BuildByClipping(noisy), BuildByTripleIntersection(noisy)}) {
      r.parallel_ok += ExpectCounts(m, c.counts, c.name, /*exact=*/false);
      ++r.models;
      for (const Vec3& v : m.polyhedron.vertices) {
        double nearest = 1.0;
        for (const Vec3& w : exact.polyhedron.vertices) nearest = std::min(nearest, (v - w).norm());
        sum_sq += nearest * nearest;
        ++count;
      }
    }
  }
  r.rms_m = std::sqrt(sum_sq / std::max(count, 1));
  return r;
}

TEST(HalfspaceModelerTest, NoiseWithin05DegAnd05MmGivesTheSameCountsAndVerticesWithin1Mm) {
  std::mt19937 rng(5);
  for (const NoisyCase& c : LargeFacedShapes()) {
    const NoiseResult r = RunNoisy(c, /*gaussian=*/false, geometry::Radians(0.5), 0.0005, rng);
    EXPECT_LT(r.rms_m, 0.001) << c.name;
    EXPECT_GE(r.parallel_ok, r.models * 9 / 10) << c.name;
    std::printf("bounded noise, %s: vertex error %.3f mm rms; parallel pairs right in %d of %d\n",
                c.name, r.rms_m * 1000, r.parallel_ok, r.models);
  }
}

TEST(HalfspaceModelerTest, GaussianNoiseOf05DegAnd05MmGivesTheSameCounts) {
  // With 1-sigma 0.5 mm offsets three orthogonal planes already put a vertex sqrt(3) x 0.5 mm
  // off on average; the counts must hold and the error stay at what the planes imply.
  std::mt19937 rng(6);
  for (const NoisyCase& c : LargeFacedShapes()) {
    const NoiseResult r = RunNoisy(c, /*gaussian=*/true, geometry::Radians(0.5), 0.0005, rng);
    EXPECT_LT(r.rms_m, 0.002) << c.name;
    EXPECT_GE(r.parallel_ok, r.models * 9 / 10) << c.name;
    std::printf("gaussian noise, %s: vertex error %.3f mm rms; parallel pairs right in %d of %d\n",
                c.name, r.rms_m * 1000, r.parallel_ok, r.models);
  }
}

TEST(HalfspaceModelerTest, BadInputIsAStatusThatNamesThePlanes) {
  const auto box = Box({0, 0, 0}, {0.04, 0.04, 0.04});
  for (auto build : {&BuildByClipping, &BuildByTripleIntersection}) {
    Model few = build(ExactPlanes(std::vector<geometry::Plane>(box.begin(), box.begin() + 3)), {});
    EXPECT_EQ(few.status, ModelStatus::kInsufficient);
    EXPECT_EQ(few.message, "a solid needs four or more planes, got 3");

    auto in = ExactPlanes(box);
    in[2].offset = NAN;
    Model nan = build(in, {});
    EXPECT_EQ(nan.status, ModelStatus::kInvalid);
    EXPECT_EQ(nan.planes, std::vector<int>{2});

    in = ExactPlanes(box);
    in[4].normal = Vec3(0, 0, -2);
    Model long_normal = build(in, {});
    EXPECT_EQ(long_normal.status, ModelStatus::kInvalid);
    EXPECT_EQ(long_normal.message,
              "plane 4 has a normal of length 2.000000; expected a unit normal");

    // No top: open toward +z.
    Model open = build(ExactPlanes(std::vector<geometry::Plane>(box.begin(), box.begin() + 5)), {});
    EXPECT_EQ(open.status, ModelStatus::kUnbounded) << open.message;

    // Parallel planes only.
    Model slabs =
        build(ExactPlanes(std::vector<geometry::Plane>{P({0, 0, 1}, 0.04), P({0, 0, -1}, 0),
                                                       P({0, 0, 1}, 0.05), P({0, 0, -1}, 0.01)}),
              {});
    EXPECT_EQ(slabs.status, ModelStatus::kUnbounded);

    // Two sensors disagree: the top seen 1 cm below the bottom.
    auto contradictory = box;
    contradictory.push_back(P({0, 0, 1}, -0.01));
    Model empty = build(ExactPlanes(contradictory), {});
    EXPECT_EQ(empty.status, ModelStatus::kEmpty);
    EXPECT_EQ(empty.planes, (std::vector<int>{4, 6}));
    EXPECT_EQ(empty.message,
              "planes 4 and 6 contradict each other: they face opposite ways and "
              "overlap by 10 mm, leaving no room for a solid between them");
  }
  Model open =
      BuildByClipping(ExactPlanes(std::vector<geometry::Plane>(box.begin(), box.begin() + 5)));
  EXPECT_EQ(open.message,
            "the planes leave the solid open toward +z; sense a surface there or "
            "give a bounding box");
}

TEST(HalfspaceModelerTest, ABoundingBoxClosesAnOpenSideAndSaysSo) {
  const auto box = Box({0, 0, 0}, {0.04, 0.04, 0.04});
  ModelOptions options;
  options.bounds = geometry::Box3(Vec3(0, 0, 0), Vec3(0.04, 0.04, 0.045));
  options.bounds_margin_m = 0;
  Model m = BuildByClipping(ExactPlanes(std::vector<geometry::Plane>(box.begin(), box.begin() + 5)),
                            options);
  ASSERT_TRUE(m.ok()) << m.message;
  EXPECT_EQ(m.box_faces, std::vector<int>{-6});  // +z
  EXPECT_NEAR(m.polyhedron.Volume(), 0.04 * 0.04 * 0.045, 1e-12);
}

TEST(HalfspaceModelerTest, InsideABoundingBoxOneTiltedTopIsEnoughAndOnlyItCountsAsSensed) {
  // The coarse model of a degraded exploration: the laser saw only a tilted top.
  ModelOptions options;
  options.bounds = geometry::Box3(Vec3(0, 0, 0), Vec3(0.04, 0.04, 0.03));
  options.bounds_margin_m = 0;
  const Vec3 n = Vec3(0.1, 0, 1).normalized();
  const geometry::Plane top = *geometry::Plane::Create(n, n.dot(Vec3(0.02, 0.02, 0.025)));
  // Exact, and as measured (0.5 deg, 0.3 mm): the directions only the box constrains are exact,
  // so no corner merges with another (a pseudo-inverse that let them would collapse the top).
  for (const double sigma_deg : {0.0, 0.5}) {
    const std::vector<SensedPlane> in = {
        {top.normal(), top.offset(), geometry::Radians(sigma_deg), sigma_deg > 0 ? 0.0003 : 0.0}};
    Model m = BuildByClipping(in, options);
    ASSERT_TRUE(m.ok()) << m.message;
    EXPECT_EQ(m.box_faces.size(), 5u);  // all but +z
    EXPECT_EQ(m.polyhedron.UsedVertexCount(), 8) << sigma_deg;
    EXPECT_NEAR(m.polyhedron.Volume(), 0.04 * 0.04 * 0.025, 1e-9);
    std::vector<bool> sensed(m.polyhedron.planes.size(), false);
    sensed[0] = true;
    const Features f = SensedFeatures(m.polyhedron, sensed);
    EXPECT_EQ(f.surfaces, 1);
    EXPECT_EQ(f.vertices, 0);
    EXPECT_EQ(f.edges, 0);
    EXPECT_EQ(ComputeFeatures(m.polyhedron).surfaces, 6);
  }
  Model none = BuildByClipping({}, options);
  EXPECT_EQ(none.status, ModelStatus::kInsufficient);
  EXPECT_EQ(none.message, "a solid inside a bounding box needs at least one plane, got 0");
}

TEST(HalfspaceModelerTest, RedundantAndRepeatedPlanesAreReported) {
  auto planes = Box({0, 0, 0}, {0.04, 0.04, 0.04});
  planes.push_back(P({0, 0, 1}, 0.09));  // far above the top: bounds nothing
  planes.push_back(planes[1]);           // the +x face again
  Model m = BuildByClipping(ExactPlanes(planes));
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(ComputeFeatures(m.polyhedron).surfaces, 6);
  EXPECT_EQ(m.redundant_planes, (std::vector<int>{6, 7}));
}

}  // namespace
}  // namespace aex::modeler
