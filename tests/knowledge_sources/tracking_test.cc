#include "knowledge_sources/tactile/tracking.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "flat_imprint.h"
#include "geometry/angles.h"
#include "geometry/polygon.h"

namespace aex::knowledge_sources::tactile {
namespace {

using aex::testing::kPadPitch;
using geometry::Polygon2;
using geometry::Vec2;
using geometry::Vec3;

// The face z = 0.03 facing up; its frame's axes are the table's x and y.
FaceFrame Face() {
  return FaceFrame::Of(*geometry::Plane::Create(Vec3::UnitZ(), 0.03), Vec3::Zero());
}

// A pad over a known face: each press reads 1 where the face is under the taxel, 0 elsewhere.
struct PadOver {
  Polygon2 face;
  int presses = 0;
  Result<BoundaryPoints> operator()(const Vec2& centre, const Vec2& along) {
    ++presses;
    const Vec2& x = along;
    const Vec2& at = centre;
    drivers::TactileImprint t;
    t.pitch_m = kPadPitch;
    Eigen::Matrix3d R;
    R.col(0) = Vec3(x.x(), x.y(), 0);
    R.col(2) = -Vec3::UnitZ();
    R.col(1) = R.col(2).cross(R.col(0));
    t.base_T_pad = geometry::Pose(R, Vec3(at.x(), at.y(), 0.03));
    t.pressure.resize(t.rows * t.cols);
    for (int r = 0; r < t.rows; ++r) {
      for (int c = 0; c < t.cols; ++c) {
        const Vec3 p = t.base_T_pad * Vec3((c - 7.5) * kPadPitch, (r - 4.5) * kPadPitch, 0);
        t.pressure[r * t.cols + c] = face.Contains(p.head<2>()) ? 1.0f : 0.0f;
      }
    }
    return BoundaryOf(t, Face());
  }
};

Polygon2 Turned(std::vector<Vec2> v, double deg) {
  for (Vec2& p : v) p = Eigen::Rotation2Dd(geometry::Radians(deg)) * p;
  return Polygon2(v);
}

// The edge a probe at `at` would have seen: the face's side nearest to it.
EdgeLine FirstEdge(const Polygon2& face, const Vec2& at, double off_deg = 0, double off_m = 0) {
  const auto& v = face.vertices();
  size_t best = 0;
  double d = 1e9;
  for (size_t i = 0; i < v.size(); ++i) {
    const double di = geometry::SegmentDistance(at, v[i], v[(i + 1) % v.size()]);
    if (di < d) d = di, best = i;
  }
  const Vec2 along = (v[(best + 1) % v.size()] - v[best]).normalized();
  const Vec2 m = Eigen::Rotation2Dd(geometry::Radians(off_deg)) * Vec2(along.y(), -along.x());
  return {m, m.dot(v[best]) + off_m, 10, 0};
}

// Each true vertex has a tracked one within `mm`, and there are as many.
void ExpectVertices(const TrackedFace& t, const Polygon2& face, double mm) {
  std::string events;
  for (const std::string& e : t.events) events += e + "\n";
  ASSERT_TRUE(t.closed) << events;
  ASSERT_EQ(t.polygon.vertices.size(), face.size()) << events;
  for (const Vec2& truth : face.vertices()) {
    double nearest = 1e9;
    for (const auto& v : t.polygon.vertices) {
      ASSERT_TRUE(v.has_value());
      nearest = std::min(nearest, (*v - truth).norm());
    }
    EXPECT_LT(nearest * 1000, mm) << truth.transpose();
  }
}

// The angles between consecutive tracked edges, as the report gives them.
std::vector<double> Angles(const TrackedFace& t) {
  std::vector<double> out;
  const auto& e = t.polygon.edges;
  for (size_t i = 0; i < e.size(); ++i) {
    const Vec2 a = e[i].normal, b = e[(i + 1) % e.size()].normal;
    out.push_back(180 - geometry::Degrees(std::acos(std::clamp(a.dot(b), -1.0, 1.0))));
  }
  return out;
}

TEST(EdgeTrackingTest, ATurnedRectangleComesOutWithItsFourCornersAndRightAngles) {
  const Polygon2 face = Turned({{-0.03, -0.02}, {0.03, -0.02}, {0.03, 0.02}, {-0.03, 0.02}}, 20);
  PadOver pad{face};
  const Vec2 seen(0.0, -0.012);
  Result<TrackedFace> t = TrackEdges(FirstEdge(face, seen), seen, kPadPitch, std::ref(pad));
  ASSERT_TRUE(t.ok());
  ExpectVertices(*t, face, 1.0);
  for (double a : Angles(*t)) EXPECT_NEAR(a, 90, 1.0) << ::testing::PrintToString(t->events);
  EXPECT_EQ(t->presses, pad.presses);
  EXPECT_LT(t->presses, 30) << t->presses;
}

TEST(EdgeTrackingTest, AFaceNarrowerThanThePadKeepsItsEdgesApart) {
  // The roof of experiment 2's house: 80 x 30 mm, narrower than the pad is long (40 mm).
  const Polygon2 face =
      Turned({{-0.04, -0.015}, {0.04, -0.015}, {0.04, 0.015}, {-0.04, 0.015}}, -35);
  PadOver pad{face};
  const Vec2 seen = Turned({{0.0, -0.008}}, -35).vertices()[0];
  Result<TrackedFace> t = TrackEdges(FirstEdge(face, seen), seen, kPadPitch, std::ref(pad));
  ASSERT_TRUE(t.ok());
  ExpectVertices(*t, face, 1.0);
  // Its 30 mm ends are shorter than the pad: one more press each, the pad turned the other way.
  for (double a : Angles(*t)) EXPECT_NEAR(a, 90, 1.0) << ::testing::PrintToString(t->events);
}

TEST(EdgeTrackingTest, AcuteObtuseAndReflexCornersAreFollowed) {
  // A triangle (60 deg corners), a hexagon (120 deg), and an L (a reflex corner, 270 deg).
  const std::vector<Polygon2> faces = {Polygon2({{-0.035, -0.02}, {0.035, -0.02}, {0.0, 0.0406}}),
                                       Turned({{0.035, 0},
                                               {0.0175, 0.0303},
                                               {-0.0175, 0.0303},
                                               {-0.035, 0},
                                               {-0.0175, -0.0303},
                                               {0.0175, -0.0303}},
                                              10),
                                       Turned({{-0.03, -0.03},
                                               {0.03, -0.03},
                                               {0.03, -0.005},
                                               {-0.005, -0.005},
                                               {-0.005, 0.03},
                                               {-0.03, 0.03}},
                                              5)};
  for (const Polygon2& face : faces) {
    PadOver pad{face};
    const Vec2 seen =
        face.Centroid() + 0.6 * (face.vertices()[0] + face.vertices()[1] - 2 * face.Centroid()) / 2;
    Result<TrackedFace> t = TrackEdges(FirstEdge(face, seen), seen, kPadPitch, std::ref(pad));
    ASSERT_TRUE(t.ok());
    SCOPED_TRACE(face.size());
    ExpectVertices(*t, face, 0.8);
  }
}

TEST(EdgeTrackingTest, AMisalignedPadIsReCentredOnTheEdge) {
  const Polygon2 face({{-0.03, -0.02}, {0.03, -0.02}, {0.03, 0.02}, {-0.03, 0.02}});
  // The probe's line 10 deg and 3 mm off: the first press along it shows the edge off the pad's
  // centre line; the pad is turned and moved onto it and pressed again.
  {
    PadOver pad{face};
    const Vec2 seen(0.0, -0.012);
    Result<TrackedFace> t =
        TrackEdges(FirstEdge(face, seen, 10, 0.003), seen, kPadPitch, std::ref(pad));
    ASSERT_TRUE(t.ok());
    EXPECT_GE(t->recentred, 1);
    ExpectVertices(*t, face, 1.0);
  }
  // 20 deg and 4 mm off.
  {
    PadOver pad{face};
    const Vec2 seen(0.005, -0.012);
    Result<TrackedFace> t =
        TrackEdges(FirstEdge(face, seen, -20, -0.004), seen, kPadPitch, std::ref(pad));
    ASSERT_TRUE(t.ok());
    EXPECT_GE(t->recentred, 1);
    ExpectVertices(*t, face, 1.0);
  }
}

TEST(EdgeTrackingTest, LostContactIsRetriedWithinABoundAndThePadsErrorsPassThrough) {
  const Polygon2 face({{-0.03, -0.02}, {0.03, -0.02}, {0.03, 0.02}, {-0.03, 0.02}});
  // A pad that reads nothing after its third press: the tracking retries twice, then stops
  // unclosed with what it had.
  PadOver over{face};
  int n = 0;
  const PressOnFace fading = [&](const Vec2& c, const Vec2& a) -> Result<BoundaryPoints> {
    if (++n > 3) return BoundaryPoints{};
    return over(c, a);
  };
  const Vec2 seen(0.0, -0.012);
  Result<TrackedFace> t = TrackEdges(FirstEdge(face, seen), seen, kPadPitch, fading);
  ASSERT_TRUE(t.ok());
  EXPECT_FALSE(t->closed);
  EXPECT_EQ(t->retried, 2);
  EXPECT_EQ(t->presses, 6);
  const PressOnFace broken = [](const Vec2&, const Vec2&) -> Result<BoundaryPoints> {
    return Unavailable("sensor failed: the pad does not answer");
  };
  Result<TrackedFace> f = TrackEdges(FirstEdge(face, seen), seen, kPadPitch, broken);
  ASSERT_FALSE(f.ok());
  EXPECT_NE(f.status().message().find("does not answer"), std::string::npos);
}

}  // namespace
}  // namespace aex::knowledge_sources::tactile
