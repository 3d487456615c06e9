#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <sstream>

#include "knowledge_sources/common/png.h"
#include "modeler/features.h"
#include "modeler/mesh_export.h"
#include "modeler/render.h"
#include "shapes.h"

namespace aex::modeler {
namespace {

using namespace aex::modeler::testing;

Model Union(const std::vector<std::vector<geometry::Plane>>& cells) {
  std::vector<std::vector<SensedPlane>> in;
  for (const auto& c : cells) in.push_back(ExactPlanes(c));
  return BuildUnion(in);
}

// Signed volume and area of a triangle list.
void Measure(const Polyhedron& p, const std::vector<Triangle>& tris, double* volume, double* area) {
  *volume = *area = 0;
  for (const Triangle& t : tris) {
    const Vec3& a = p.vertices[t.vertices[0]];
    const Vec3& b = p.vertices[t.vertices[1]];
    const Vec3& c = p.vertices[t.vertices[2]];
    *volume += a.dot(b.cross(c)) / 6.0;
    *area += 0.5 * (b - a).cross(c - a).norm();
    // Counter-clockwise seen from outside: the triangle's normal is its plane's.
    EXPECT_GT((b - a).cross(c - a).dot(p.planes[t.plane].normal()), 0.0);
  }
}

TEST(ExportTest, TrianglesCoverEveryFaceIncludingHolesAndTwoLoopPlanes) {
  // A small block standing in the middle of a larger one: the larger top has a hole.
  Model m =
      Union({Box({0, 0, 0}, {0.06, 0.06, 0.02}), Box({0.02, 0.02, 0.02}, {0.04, 0.04, 0.04})});
  ASSERT_TRUE(m.ok()) << m.message;
  int holes = 0;
  for (const PolyFace& f : m.polyhedron.faces) holes += f.is_hole;
  EXPECT_EQ(holes, 1);
  EXPECT_EQ(m.polyhedron.EulerPoincare(), 2);
  double volume, area;
  Measure(m.polyhedron, Triangulate(m.polyhedron), &volume, &area);
  EXPECT_NEAR(volume, 0.06 * 0.06 * 0.02 + 0.02 * 0.02 * 0.02, 1e-12);
  // Bottom, top with hole + small top, four big sides, four small sides.
  EXPECT_NEAR(area, 2 * 0.06 * 0.06 + 4 * 0.06 * 0.02 + 4 * 0.02 * 0.02, 1e-12);

  Model wedge = Union(WedgeOnBlock());
  Measure(wedge.polyhedron, Triangulate(wedge.polyhedron), &volume, &area);
  EXPECT_NEAR(volume, ComputeFeatures(wedge.polyhedron).volume_m3, 1e-12);
}

TEST(ExportTest, ObjPlyStlHoldTheModel) {
  Model m = BuildByClipping(ExactPlanes(Box({0, 0, 0}, {0.04, 0.03, 0.02})));
  ASSERT_TRUE(m.ok());
  const std::string obj = ToObj(m.polyhedron, "block");
  int v = 0, f = 0;
  std::istringstream lines(obj);
  for (std::string line; std::getline(lines, line);) {
    v += line.rfind("v ", 0) == 0;
    f += line.rfind("f ", 0) == 0;
  }
  EXPECT_EQ(v, 8);
  EXPECT_EQ(f, 6);
  EXPECT_NE(obj.find("o block"), std::string::npos);

  const std::string ply = ToPly(m.polyhedron);
  EXPECT_NE(ply.find("element vertex 8\n"), std::string::npos);
  EXPECT_NE(ply.find("element face 6\n"), std::string::npos);

  const std::string stl = ToStl(m.polyhedron, "block");
  size_t facets = 0;
  for (size_t at = stl.find("facet normal"); at != std::string::npos;
       at = stl.find("facet normal", at + 1))
    ++facets;
  EXPECT_EQ(facets, 12u);
  EXPECT_EQ(stl.rfind("solid block\n", 0), 0u);
  EXPECT_NE(stl.find("endsolid block"), std::string::npos);
}

TEST(ExportTest, PngShowsTheModel) {
  Model m = Union(Experiment3Cells());
  ASSERT_TRUE(m.ok());
  View view;
  const std::vector<uint8_t> grey = RenderGrey(m.polyhedron, view);
  const std::vector<uint8_t> png = knowledge_sources::EncodePngGrey(grey, view.width, view.height);
  // A PNG that a standard decoder reads back to the same pixels.
  cv::Mat decoded = cv::imdecode(png, cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(decoded.empty());
  ASSERT_EQ(decoded.cols, view.width);
  ASSERT_EQ(decoded.rows, view.height);
  ASSERT_EQ(decoded.type(), CV_8UC1);
  EXPECT_EQ(std::vector<uint8_t>(decoded.begin<uint8_t>(), decoded.end<uint8_t>()), grey);
  // The object fills a good part of the frame, with shaded faces and drawn edges.
  int object = 0, edges = 0;
  std::set<uint8_t> shades;
  for (uint8_t g : grey) {
    object += g != 255;
    edges += g == 20;
    if (g != 255 && g != 20) shades.insert(g);
  }
  EXPECT_GT(object, view.width * view.height / 8);
  EXPECT_GT(edges, 300);
  EXPECT_GE(shades.size(), 3u);  // at least three faces visible, each its own grey
  if (const char* dir = std::getenv("AEX_TEST_OUTPUT")) {
    FILE* out = std::fopen((std::string(dir) + "/experiment3.png").c_str(), "wb");
    std::fwrite(png.data(), 1, png.size(), out);
    std::fclose(out);
  }
}

}  // namespace
}  // namespace aex::modeler
