#include "modeler/evidence_model.h"

#include <gtest/gtest.h>

#include "geometry/polygon.h"
#include "modeler/features.h"
#include "modeler/mesh_export.h"
#include "shapes.h"

namespace aex::modeler {
namespace {

using namespace aex::modeler::testing;

// The distinct planes of a union and, per plane, three points measured about the middle of
// the largest triangle of its faces (as the laser's normal mechanism takes them, a few
// millimetres apart); with `every_triangle`, three about the middle of each of its triangles
// too.
struct Sensed {
  std::vector<SensedPlane> planes;
  Evidence evidence;
  geometry::Box3 bounds;
};

Sensed SenseUnion(const std::vector<std::vector<geometry::Plane>>& cells,
                  bool every_triangle = false) {
  std::vector<std::vector<SensedPlane>> in;
  for (const auto& c : cells) in.push_back(ExactPlanes(c));
  Model truth = BuildUnion(in);
  EXPECT_TRUE(truth.ok());
  Sensed s;
  s.bounds = truth.polyhedron.Bounds();
  for (const auto& p : truth.polyhedron.planes) s.planes.push_back({p.normal(), p.offset(), 0, 0});
  s.evidence.patches.resize(s.planes.size());
  // Three points about the middle of the largest triangle of each face, all on the face.
  std::vector<double> best_area(s.planes.size(), 0.0);
  std::vector<Vec3> best_centre(s.planes.size(), Vec3::Zero());
  std::vector<const Triangle*> best(s.planes.size(), nullptr);
  const std::vector<Triangle> triangles = Triangulate(truth.polyhedron);
  for (const Triangle& t : triangles) {
    const Vec3& a = truth.polyhedron.vertices[t.vertices[0]];
    const Vec3& b = truth.polyhedron.vertices[t.vertices[1]];
    const Vec3& c = truth.polyhedron.vertices[t.vertices[2]];
    const double area = 0.5 * (b - a).cross(c - a).norm();
    if (area > best_area[t.plane]) best_area[t.plane] = area, best[t.plane] = &t;
    if (every_triangle) {
      for (const Vec3* corner : {&a, &b, &c})
        s.evidence.patches[t.plane].push_back((2 * (a + b + c) / 3.0 + *corner) / 3.0);
    }
  }
  for (size_t q = 0; q < s.planes.size(); ++q) {
    if (best[q] == nullptr) continue;
    const Vec3& a = truth.polyhedron.vertices[best[q]->vertices[0]];
    const Vec3& b = truth.polyhedron.vertices[best[q]->vertices[1]];
    const Vec3& c = truth.polyhedron.vertices[best[q]->vertices[2]];
    const Vec3 centre = (a + b + c) / 3.0;
    // Points a third of the way from the centre toward each corner: inside the triangle.
    for (const Vec3* corner : {&a, &b, &c})
      s.evidence.patches[q].push_back(centre + (*corner - centre) / 3.0);
  }
  return s;
}

EvidenceOptions OptionsFor(const Sensed& s) {
  EvidenceOptions options;
  options.model.bounds = s.bounds;
  return options;
}

TEST(EvidenceModelTest, MeasuredFacesBringBackWhatTheInnerFacesCutAway) {
  Sensed s = SenseUnion(EllOfTwoBoxes());
  EvidenceOptions options = OptionsFor(s);
  Evidence none;
  EvidenceModel convex = BuildFromEvidence(s.planes, none, options);
  ASSERT_TRUE(convex.model.ok()) << convex.model.message;
  EXPECT_EQ(ComputeFeatures(convex.model.polyhedron).vertices, 8);
  EXPECT_NEAR(convex.model.polyhedron.Volume(), 0.02 * 0.02 * 0.02, 1e-12);

  EvidenceModel m = BuildFromEvidence(s.planes, s.evidence, options);
  ASSERT_TRUE(m.model.ok()) << m.model.message;
  const Features f = ComputeFeatures(m.model.polyhedron);
  EXPECT_EQ(f.surfaces, 8);
  EXPECT_EQ(f.vertices, 12);
  EXPECT_EQ(f.edges, 18);
  EXPECT_NEAR(f.volume_m3, (0.04 * 0.02 + 0.02 * 0.03) * 0.02, 1e-12);
  EXPECT_EQ(m.unconfirmed.size(), 12u);  // nothing touched a vertex yet
}

TEST(EvidenceModelTest, Experiment3ObjectFromItsPlanesAndMeasuredFaces) {
  Sensed s = SenseUnion(Experiment3Cells());
  EvidenceOptions options = OptionsFor(s);
  EvidenceModel m = BuildFromEvidence(s.planes, s.evidence, options);
  ASSERT_TRUE(m.model.ok()) << m.model.message;
  const Features f = ComputeFeatures(m.model.polyhedron);
  EXPECT_EQ(f.surfaces, 9);
  EXPECT_EQ(f.vertices, 14);
  EXPECT_EQ(f.parallel_pairs, 4);
  EXPECT_NEAR(f.volume_m3, geometry::Polygon2(Experiment3Outline()).Area() * 0.03, 1e-12);
}

// A notch: two towers 40 mm tall on a middle 15 mm tall, its planes 0.4 mm uncertain (1 sigma).
// Readings on a tower's top at the notch's edge, the spot half over the edge, land 0.3 mm
// beyond the plane of the tower's inner wall: within that plane's uncertainty, they say nothing
// about the cell over the notch. Readings 3 mm beyond the wall say there is material there; one
// such reading alone does not (a stray's).
TEST(EvidenceModelTest, AReadingAtAnEdgeWithinThePlanesUncertaintyFillsNoCellBeyondIt) {
  Sensed s = SenseUnion({Box({0, 0, 0}, {0.02, 0.03, 0.04}), Box({0.02, 0, 0}, {0.05, 0.03, 0.015}),
                         Box({0.05, 0, 0}, {0.07, 0.03, 0.04})},
                        true);
  for (SensedPlane& p : s.planes) p.sigma_offset_m = 0.0004;
  size_t top = s.planes.size();
  for (size_t q = 0; q < s.planes.size(); ++q) {
    if (s.planes[q].normal.z() > 0.999 && std::abs(s.planes[q].offset - 0.04) < 1e-9) top = q;
  }
  ASSERT_LT(top, s.planes.size());
  EvidenceOptions options = OptionsFor(s);
  auto features = [&] {
    EvidenceModel m = BuildFromEvidence(s.planes, s.evidence, options);
    EXPECT_TRUE(m.model.ok()) << m.model.message;
    return ComputeFeatures(m.model.polyhedron);
  };
  const Features notch = features();
  EXPECT_EQ(notch.surfaces, 9);
  EXPECT_EQ(notch.vertices, 16);

  std::vector<Vec3>& readings = s.evidence.patches[top];
  readings.push_back(Vec3(0.0203, 0.012, 0.04));
  readings.push_back(Vec3(0.0203, 0.018, 0.04));
  const Features edge = features();
  EXPECT_EQ(edge.surfaces, 9);
  EXPECT_EQ(edge.vertices, 16);
  EXPECT_NEAR(edge.volume_m3, notch.volume_m3, 1e-12);

  options.seed_margin_sigmas = 0;  // the points taken at their word: the notch is filled
  options.seed_margin_m = 0;
  EXPECT_EQ(features().vertices, 8);

  options = OptionsFor(s);
  readings.resize(readings.size() - 2);
  readings.push_back(Vec3(0.023, 0.015, 0.04));
  EXPECT_EQ(features().vertices, 16);  // one reading over the notch: a stray's
  readings.push_back(Vec3(0.023, 0.02, 0.04));
  EXPECT_EQ(features().vertices, 8);
}

// The same notch, a reading on a tower's inner wall 1.5 mm off the wall's plane into the notch
// (a stray, or the spot half over the wall's edge): it is material just inside the wall,
// wherever the fit put the plane, not over the notch. Two such readings taken where they lie
// would fill the notch (random-concave-1026's U had its slot filled so).
TEST(EvidenceModelTest, AReadingOffItsOwnFacesPlaneFillsNoCellBeyondIt) {
  Sensed s = SenseUnion({Box({0, 0, 0}, {0.02, 0.03, 0.04}), Box({0.02, 0, 0}, {0.05, 0.03, 0.015}),
                         Box({0.05, 0, 0}, {0.07, 0.03, 0.04})},
                        true);
  size_t wall = s.planes.size();
  for (size_t q = 0; q < s.planes.size(); ++q) {
    if (s.planes[q].normal.x() > 0.999 && std::abs(s.planes[q].offset - 0.02) < 1e-9) wall = q;
  }
  ASSERT_LT(wall, s.planes.size());
  s.evidence.patches[wall].push_back(Vec3(0.0215, 0.012, 0.03));
  s.evidence.patches[wall].push_back(Vec3(0.0215, 0.018, 0.03));
  EvidenceModel m = BuildFromEvidence(s.planes, s.evidence, OptionsFor(s));
  ASSERT_TRUE(m.model.ok()) << m.model.message;
  const Features f = ComputeFeatures(m.model.polyhedron);
  EXPECT_EQ(f.surfaces, 9);
  EXPECT_EQ(f.vertices, 16);
  EXPECT_TRUE(m.buried.empty());
}

// The notch without the far tower's inner wall (nobody sensed it): the cell over the notch is
// one with the far tower, whose top fills it, and the model is the bounding block. The near
// tower's inner wall has that material in front of every reading on it, to the far tower's
// outer side 50 mm beyond; so has the notch's floor, to the towers' top 25 mm above.
TEST(EvidenceModelTest, FacesWithMaterialInFrontOfTheirReadingsAreListedWithHowDeep) {
  Sensed s = SenseUnion({Box({0, 0, 0}, {0.02, 0.03, 0.04}), Box({0.02, 0, 0}, {0.05, 0.03, 0.015}),
                         Box({0.05, 0, 0}, {0.07, 0.03, 0.04})},
                        true);
  const auto find = [&](const Vec3& normal, double offset) {
    for (size_t q = 0; q < s.planes.size(); ++q) {
      if (s.planes[q].normal.dot(normal) > 0.999 && std::abs(s.planes[q].offset - offset) < 1e-9)
        return static_cast<int>(q);
    }
    return -1;
  };
  const int far = find(-Vec3::UnitX(), -0.05);
  ASSERT_GE(far, 0);
  s.planes.erase(s.planes.begin() + far);
  s.evidence.patches.erase(s.evidence.patches.begin() + far);
  const int wall = find(Vec3::UnitX(), 0.02), floor = find(Vec3::UnitZ(), 0.015);
  ASSERT_GE(wall, 0);
  ASSERT_GE(floor, 0);
  EvidenceModel m = BuildFromEvidence(s.planes, s.evidence, OptionsFor(s));
  ASSERT_TRUE(m.model.ok()) << m.model.message;
  EXPECT_EQ(ComputeFeatures(m.model.polyhedron).vertices, 8);
  ASSERT_EQ(m.buried.size(), 2u);
  for (const BuriedFace& b : m.buried) {
    EXPECT_EQ(b.buried, b.points);
    EXPECT_GT(b.points, 2);
    if (b.plane == wall) {
      EXPECT_NEAR(b.depth_m, 0.05, 0.0015);
      EXPECT_GT(b.lowest_z_m, 0.015);
      EXPECT_LT(b.lowest_z_m, 0.025);
    } else {
      EXPECT_EQ(b.plane, floor);
      EXPECT_NEAR(b.depth_m, 0.025, 0.0015);
      EXPECT_NEAR(b.lowest_z_m, 0.015, 1e-9);
    }
  }
}

TEST(EvidenceModelTest, ConfirmedVerticesAreNotAskedForAndRejectedOnesAreRemoved) {
  Sensed s = SenseUnion(EllOfTwoBoxes());
  EvidenceOptions options = OptionsFor(s);
  s.evidence.confirmed_vertices = {Vec3(0, 0, 0), Vec3(0.0005, 0.05, 0.02)};
  EvidenceModel m = BuildFromEvidence(s.planes, s.evidence, options);
  EXPECT_EQ(m.unconfirmed.size(), 10u);
  // Touch finds nothing at the end of the short arm: that arm goes.
  s.evidence.rejected_vertices = {Vec3(0.04, 0.0, 0.02)};
  EvidenceModel cut = BuildFromEvidence(s.planes, s.evidence, options);
  ASSERT_TRUE(cut.model.ok());
  for (const Vec3& v : cut.model.polyhedron.vertices)
    EXPECT_GT((v - Vec3(0.04, 0, 0.02)).norm(), 0.01);
  EXPECT_EQ(ComputeFeatures(cut.model.polyhedron).vertices, 8);
  EXPECT_NEAR(cut.model.polyhedron.Volume(), 0.02 * 0.05 * 0.02, 1e-12);
}

TEST(EvidenceModelTest, NeedsBounds) {
  EvidenceModel m = BuildFromEvidence(ExactPlanes(Box({0, 0, 0}, {1, 1, 1})), {}, {});
  EXPECT_EQ(m.model.status, ModelStatus::kInsufficient);
  EXPECT_EQ(m.model.message, "a model from evidence needs the object's bounding box");
}

}  // namespace
}  // namespace aex::modeler
