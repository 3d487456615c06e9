#include "modeler/render.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "geometry/angles.h"
#include "modeler/mesh_export.h"

namespace aex::modeler {

namespace {

// The camera's axes for a view: `back` points from the scene toward the viewer.
struct Camera {
  Vec3 back, right, up;
  explicit Camera(const View& view) {
    const double az = geometry::Radians(view.azimuth_deg);
    const double el = geometry::Radians(view.elevation_deg);
    back = Vec3(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    right = Vec3::UnitZ().cross(back).normalized();
    up = back.cross(right);
  }
  // The largest distance of a point from `centre` across the picture.
  double Extent(const std::vector<Vec3>& points, const Vec3& centre) const {
    double extent = 1e-9;
    for (const Vec3& v : points) {
      extent =
          std::max({extent, std::abs((v - centre).dot(right)), std::abs((v - centre).dot(up))});
    }
    return extent;
  }
};

void Draw(const Polyhedron& p, const Camera& cam, const Vec3& centre, double extent,
          const View& view, std::vector<double>* depth, std::vector<uint8_t>* image) {
  if (p.faces.empty()) return;
  const int w = view.width, h = view.height;
  const Vec3 light = (cam.back + 0.5 * cam.up + 0.3 * cam.right).normalized();
  const double scale = 0.45 * std::min(w, h) / extent;
  auto project = [&](const Vec3& v) {
    const Vec3 r = v - centre;
    return Vec3(0.5 * w + scale * r.dot(cam.right), 0.5 * h - scale * r.dot(cam.up),
                r.dot(cam.back));
  };
  for (const Triangle& t : Triangulate(p)) {
    const Vec3& n = p.planes[t.plane].normal();
    if (n.dot(cam.back) <= 0) continue;  // facing away
    const uint8_t shade = static_cast<uint8_t>(60 + 170 * std::max(0.0, n.dot(light)));
    const Vec3 a = project(p.vertices[t.vertices[0]]), b = project(p.vertices[t.vertices[1]]),
               c = project(p.vertices[t.vertices[2]]);
    const int x0 = std::max(0, static_cast<int>(std::floor(std::min({a.x(), b.x(), c.x()}))));
    const int x1 = std::min(w - 1, static_cast<int>(std::ceil(std::max({a.x(), b.x(), c.x()}))));
    const int y0 = std::max(0, static_cast<int>(std::floor(std::min({a.y(), b.y(), c.y()}))));
    const int y1 = std::min(h - 1, static_cast<int>(std::ceil(std::max({a.y(), b.y(), c.y()}))));
    const double area = (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
    if (std::abs(area) < 1e-12) continue;
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        const double px = x + 0.5, py = y + 0.5;
        const double wa = ((b.x() - px) * (c.y() - py) - (b.y() - py) * (c.x() - px)) / area;
        const double wb = ((c.x() - px) * (a.y() - py) - (c.y() - py) * (a.x() - px)) / area;
        const double wc = 1.0 - wa - wb;
        if (wa < 0 || wb < 0 || wc < 0) continue;
        const double z = wa * a.z() + wb * b.z() + wc * c.z();
        const size_t i = static_cast<size_t>(y) * w + x;
        if (z > (*depth)[i]) {
          (*depth)[i] = z;
          (*image)[i] = shade;
        }
      }
    }
  }
  // Edges on top, where they are not hidden (a small depth allowance).
  const double allowance = 1e-3 * extent;
  for (const Edge& e : p.Edges()) {
    const Vec3 a = project(p.vertices[e.vertices[0]]), b = project(p.vertices[e.vertices[1]]);
    const int steps = static_cast<int>(std::ceil((b - a).head<2>().norm())) + 1;
    for (int s = 0; s <= steps; ++s) {
      const Vec3 q = a + (b - a) * (static_cast<double>(s) / steps);
      const int x = static_cast<int>(q.x()), y = static_cast<int>(q.y());
      if (x < 0 || y < 0 || x >= w || y >= h) continue;
      const size_t i = static_cast<size_t>(y) * w + x;
      if (q.z() >= (*depth)[i] - allowance) (*image)[i] = 20;
    }
  }
}

}  // namespace

std::vector<uint8_t> RenderGrey(const Polyhedron& p, const View& view) {
  std::vector<uint8_t> image(static_cast<size_t>(view.width) * view.height, 255);
  if (p.faces.empty()) return image;
  const Camera cam(view);
  const Vec3 centre = p.Bounds().Center();
  std::vector<double> depth(image.size(), -std::numeric_limits<double>::infinity());
  Draw(p, cam, centre, cam.Extent(p.vertices, centre), view, &depth, &image);
  return image;
}

std::vector<uint8_t> RenderGrey(const std::vector<Polyhedron>& solids, const geometry::Box3& frame,
                                const View& view) {
  std::vector<uint8_t> image(static_cast<size_t>(view.width) * view.height, 255);
  const Camera cam(view);
  const Vec3 centre = frame.Center();
  std::vector<Vec3> corners;
  for (int i = 0; i < 8; ++i) {
    corners.emplace_back(i & 1 ? frame.max().x() : frame.min().x(),
                         i & 2 ? frame.max().y() : frame.min().y(),
                         i & 4 ? frame.max().z() : frame.min().z());
  }
  const double extent = cam.Extent(corners, centre);
  std::vector<double> depth(image.size(), -std::numeric_limits<double>::infinity());
  for (const Polyhedron& p : solids) Draw(p, cam, centre, extent, view, &depth, &image);
  return image;
}

}  // namespace aex::modeler
