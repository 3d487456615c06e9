#include "modeler/render.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "modeler/mesh_export.h"

namespace aex::modeler {

namespace {

uint32_t Crc32(const uint8_t* data, size_t n, uint32_t crc = 0) {
  static const std::array<uint32_t, 256> table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = c & 1 ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  crc = ~crc;
  for (size_t i = 0; i < n; ++i) crc = table[(crc ^ data[i]) & 0xff] ^ (crc >> 8);
  return ~crc;
}

void Put32(std::vector<uint8_t>* out, uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out->push_back(static_cast<uint8_t>(v >> s));
}

void Chunk(std::vector<uint8_t>* out, const char type[4], const std::vector<uint8_t>& data) {
  Put32(out, static_cast<uint32_t>(data.size()));
  std::vector<uint8_t> body(type, type + 4);
  body.insert(body.end(), data.begin(), data.end());
  out->insert(out->end(), body.begin(), body.end());
  Put32(out, Crc32(body.data(), body.size()));
}

}  // namespace

std::vector<uint8_t> EncodePngGrey(const std::vector<uint8_t>& pixels, int width, int height) {
  std::vector<uint8_t> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  std::vector<uint8_t> header;
  Put32(&header, static_cast<uint32_t>(width));
  Put32(&header, static_cast<uint32_t>(height));
  header.insert(header.end(), {8, 0, 0, 0, 0});  // 8-bit grey, deflate, no filter, no interlace
  Chunk(&png, "IHDR", header);
  // The raw scanlines, each with filter byte 0.
  std::vector<uint8_t> raw;
  raw.reserve(static_cast<size_t>(height) * (width + 1));
  for (int y = 0; y < height; ++y) {
    raw.push_back(0);
    raw.insert(raw.end(), pixels.begin() + static_cast<long>(y) * width,
               pixels.begin() + static_cast<long>(y + 1) * width);
  }
  // zlib stream of stored blocks.
  std::vector<uint8_t> z = {0x78, 0x01};
  uint32_t a = 1, b = 0;
  for (uint8_t c : raw) {
    a = (a + c) % 65521;
    b = (b + a) % 65521;
  }
  for (size_t at = 0; at < raw.size() || raw.empty(); at += 65535) {
    const size_t n = std::min<size_t>(65535, raw.size() - at);
    z.push_back(at + n >= raw.size() ? 1 : 0);
    z.push_back(static_cast<uint8_t>(n & 0xff));
    z.push_back(static_cast<uint8_t>(n >> 8));
    z.push_back(static_cast<uint8_t>(~n & 0xff));
    z.push_back(static_cast<uint8_t>((~n >> 8) & 0xff));
    z.insert(z.end(), raw.begin() + static_cast<long>(at), raw.begin() + static_cast<long>(at + n));
    if (raw.empty()) break;
  }
  Put32(&z, (b << 16) | a);
  Chunk(&png, "IDAT", z);
  Chunk(&png, "IEND", {});
  return png;
}

std::vector<uint8_t> RenderGrey(const Polyhedron& p, const View& view) {
  const int w = view.width, h = view.height;
  std::vector<uint8_t> image(static_cast<size_t>(w) * h, 255);
  if (p.faces.empty()) return image;
  const double az = view.azimuth_deg * M_PI / 180, el = view.elevation_deg * M_PI / 180;
  // Camera axes: `back` points from the scene toward the viewer.
  const Vec3 back(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
  const Vec3 right = Vec3::UnitZ().cross(back).normalized();
  const Vec3 up = back.cross(right);
  const Vec3 light = (back + 0.5 * up + 0.3 * right).normalized();
  const geometry::Box3 bounds = p.Bounds();
  const Vec3 centre = bounds.Center();
  double extent = 1e-9;
  for (const Vec3& v : p.vertices) {
    extent = std::max({extent, std::abs((v - centre).dot(right)), std::abs((v - centre).dot(up))});
  }
  const double scale = 0.45 * std::min(w, h) / extent;
  auto project = [&](const Vec3& v) {
    const Vec3 r = v - centre;
    return Vec3(0.5 * w + scale * r.dot(right), 0.5 * h - scale * r.dot(up), r.dot(back));
  };
  std::vector<double> depth(image.size(), -std::numeric_limits<double>::infinity());
  for (const Triangle& t : Triangulate(p)) {
    const Vec3& n = p.planes[t.plane].normal();
    if (n.dot(back) <= 0) continue;  // facing away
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
        if (z > depth[i]) {
          depth[i] = z;
          image[i] = shade;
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
      if (q.z() >= depth[i] - allowance) image[i] = 20;
    }
  }
  return image;
}

std::vector<uint8_t> RenderPng(const Polyhedron& p, const View& view) {
  return EncodePngGrey(RenderGrey(p, view), view.width, view.height);
}

}  // namespace aex::modeler
