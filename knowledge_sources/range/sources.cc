#include "knowledge_sources/range/sources.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "geometry/angles.h"
#include "geometry/polygon.h"
#include "geometry/polyhedron.h"
#include "geometry/polytope.h"
#include "knowledge_sources/common/post_objects.h"
#include "knowledge_sources/common/retry.h"
#include "knowledge_sources/range/face_view.h"
#include "knowledge_sources/range/outline.h"
#include "knowledge_sources/range/planar_patches.h"
#include "knowledge_sources/range/scan.h"
#include "knowledge_sources/range/segmentation.h"
#include "knowledge_sources/range/surface_count.h"
#include "knowledge_sources/range/surface_normal.h"
#include "knowledge_sources/range/workspace_scan.h"

namespace aex::knowledge_sources::range {

namespace {

using namespace aex::blackboard;
using geometry::Box3;
using geometry::Plane;
using geometry::Pose;
using geometry::Vec2;
using geometry::Vec3;

constexpr double kInch = 0.0254;

// The laser and the arm, with the calibrated mount.
using Laser = Mounted<drivers::RangeSensor>;

bool OpenLaser(const Devices& devices, ActionBatch* batch, Laser* laser) {
  return OpenMounted(devices.range, devices.arm, "range", "laser", batch, laser);
}

// One reading with the flange at `flange`, taken again (up to kDeviceAttempts in all) when it
// timed out or dropped out by chance.
Result<drivers::RangeReading> ReadPoint(const Laser& laser, const Pose& flange) {
  const auto read = [&] { return RetryOnTimeout([&] { return laser.sensor->Point(flange); }); };
  Result<drivers::RangeReading> r = read();
  for (int i = 1; i < kDeviceAttempts && r.ok() && !r->valid && r->transient; ++i) r = read();
  return r;
}

// Objects that have `needed` and not yet `missing`.
std::vector<EntityId> ObjectsWithout(const State& state, const std::vector<std::string>& needed,
                                     const std::string& missing) {
  std::vector<EntityId> out;
  for (EntityId o : state.EntitiesOfKind(EntityKind::kObject)) {
    bool ok = state.Current(o, missing) == nullptr;
    for (const std::string& n : needed) ok = ok && state.Current(o, n) != nullptr;
    if (ok) out.push_back(o);
  }
  return out;
}

// The object's box and the height to look down from; false (batch failed) when it is gone.
bool ObjectBox(const State& state, EntityId object, ActionBatch* batch, Box3* box,
               double* table_z) {
  const Descriptor* b = state.Current(object, "object.bbox");
  if (b == nullptr) {
    batch->Fail(FailureKind::kTargetGone, "target vanished: the object has no box any more");
    return false;
  }
  *box = std::get<Box3>(b->value);
  *table_z = TableZ(state, object);
  return true;
}

// Whether the object's box is under 6 mm tall: a thin object's (as the data integration calls
// it, before it has), for the pad's composite imprint rather than the laser's faces.
bool ThinBox(const State& state, EntityId object) {
  const Descriptor* b = state.Current(object, "object.bbox");
  const double height = b != nullptr ? std::get<Box3>(b->value).Size().z() : 0;
  return height > 0 && height < 0.006;
}

// The laser, and the object's box and table height; false (the batch failed) without them.
bool OpenOnObject(const State& state, EntityId object, const Devices& devices, ActionBatch* batch,
                  Laser* laser, Box3* box, double* table_z) {
  return OpenLaser(devices, batch, laser) && ObjectBox(state, object, batch, box, table_z);
}

// Points measured on a known surface of `object` near these (within 1.5 mm of its plane or
// its points): the find is not new.
bool KnownSurface(const State& state, EntityId object, const std::vector<Vec3>& points) {
  Vec3 c = Vec3::Zero();
  for (const Vec3& p : points) c += p;
  c /= static_cast<double>(points.size());
  for (EntityId s : state.Children(object, EntityKind::kSurface)) {
    if (const Descriptor* plane = state.Current(s, "surface.plane")) {
      const Plane& pl = std::get<Plane>(plane->value);
      int on = 0;
      for (const Vec3& p : points) on += std::abs(pl.SignedDistance(p)) < 0.0015 ? 1 : 0;
      if (on * 10 >= static_cast<int>(points.size()) * 8) return true;
    }
    if (const Descriptor* pts = state.Current(s, "surface.points")) {
      for (const Vec3& q : std::get<std::vector<Vec3>>(pts->value)) {
        if ((q - c).norm() < 0.002) return true;
      }
    }
  }
  return false;
}

// How far `x` lies outside `box` (0 inside).
double BoxDistance(const Box3& box, const Vec3& x) {
  const Vec3 below = box.min() - x, above = x - box.max();
  return below.cwiseMax(above).cwiseMax(0.0).norm();
}

// At most `n` of the points, evenly through the list.
std::vector<Vec3> Subsample(const std::vector<Vec3>& points, size_t n) {
  if (points.size() <= n) return points;
  std::vector<Vec3> out;
  for (size_t i = 0; i < n; ++i) out.push_back(points[i * points.size() / n]);
  return out;
}

PostOptions PlaneOptions(double baseline_m,
                         DescriptorStatus status = DescriptorStatus::kHypothesized) {
  PostOptions p = PostOptions::WithStatus(status);
  // Tilt from a patch `baseline_m` across with ~0.1 mm of noise, calibration and bias each.
  const double sigma_n = std::max(0.002, 1.5e-4 / baseline_m);
  p.uncertainty.covariance = {sigma_n * sigma_n, 0, 0, 0.0004 * 0.0004};
  return p;
}

// The reference's three-point measurement (section 4.2.3), made checkable: four readings along
// `beam` at aim +- r t1, aim +- r t2 (windows 90 mm back along the beam), the plane through them
// by Newell's method, and a fifth at the aim that, like the four, must lie within 0.25 mm of
// it. A reading with no return, or one off the plane (the patch reached a neighbouring face),
// halves r, down to three times.
struct Patch {
  Plane plane;
  std::vector<drivers::RangeReading> readings;
  double baseline_m = 0;
};
Result<Patch> MeasurePatch(const Laser& laser, const Vec3& aim, const Vec3& beam, const Vec3& t1,
                           const Vec3& t2, double r) {
  std::string why = "no return";
  Patch out;
  for (int attempt = 0; attempt < 4; ++attempt, r *= 0.5) {
    std::vector<Vec3> points;
    for (const Vec3& offset :
         {Vec3(r * t1), Vec3(r * t2), Vec3(-r * t1), Vec3(-r * t2), Vec3(Vec3::Zero())}) {
      Result<drivers::RangeReading> reading =
          ReadPoint(laser, FlangeFor(laser.mount, aim + offset - 0.09 * beam, beam));
      if (!reading.ok()) return reading.status();
      out.readings.push_back(*reading);
      if (!reading->valid) {
        why = "no return (" + reading->invalid_reason + ")";
        break;
      }
      points.push_back(reading->point);
    }
    if (points.size() < 5) continue;
    Result<Plane> plane =
        NormalFromPoints(std::span<const Vec3>(points.data(), 4), aim - 0.09 * beam);
    if (!plane.ok()) {
      why = plane.status().message();
      continue;
    }
    double worst = 0;
    for (const Vec3& p : points) worst = std::max(worst, std::abs(plane->SignedDistance(p)));
    if (worst > 0.00025) {
      why = "the points are not on one plane (" + std::to_string(worst * 1000) + " mm off)";
      continue;
    }
    out.plane = *plane;
    out.baseline_m = 2 * r;
    return out;
  }
  return NotFound("no plane: " + why + " down to " + std::to_string(r * 2000) +
                  " mm around the aim point");
}

// A range image of `region` (x, y) with the beam down, `step_m` apart, kept as an observation;
// nullopt (the batch failed) when the scan fails or every reading of the `what` is missing.
std::optional<RangeImage> ImageDown(const Laser& laser, const geometry::Box2& region, double step_m,
                                    double window_z, const std::string& what, ActionBatch* batch) {
  const Vec2 size = region.Size();
  const int cols = std::max(2, static_cast<int>(std::ceil(size.x() / step_m)) + 1);
  const int rows = std::max(2, static_cast<int>(std::ceil(size.y() / step_m)) + 1);
  RangeImage image;
  image.rows = rows;
  image.cols = cols;
  image.step_x_m = size.x() / (cols - 1);
  image.step_y_m = size.y() / (rows - 1);
  image.origin = region.min();
  const Pose corner =
      FlangeFor(laser.mount, Vec3(region.min().x(), region.min().y(), window_z), -Vec3::UnitZ());
  Result<std::vector<drivers::RangeReading>> r = RetryOnTimeout([&] {
    return laser.sensor->Grid(corner, Vec3(size.x(), 0, 0), Vec3(0, size.y(), 0), rows, cols);
  });
  // What was inside the standoff (taller than the window allowed for) again from higher up.
  for (int raise = 1; raise <= 2 && r.ok(); ++raise) {
    if (std::none_of(r->begin(), r->end(),
                     [](const drivers::RangeReading& x) { return x.too_close; }))
      break;
    const Pose higher =
        FlangeFor(laser.mount, Vec3(region.min().x(), region.min().y(), window_z + 0.075 * raise),
                  -Vec3::UnitZ());
    Result<std::vector<drivers::RangeReading>> again = RetryOnTimeout([&] {
      return laser.sensor->Grid(higher, Vec3(size.x(), 0, 0), Vec3(0, size.y(), 0), rows, cols);
    });
    if (!again.ok()) {
      r = again.status();
      break;
    }
    for (size_t i = 0; i < r->size() && i < again->size(); ++i) {
      if ((*r)[i].too_close) (*r)[i] = (*again)[i];
    }
  }
  laser.SetTime(batch);
  if (!r.ok()) {
    batch->Fail(FailureOf(r.status()));
    return std::nullopt;
  }
  batch->AddObservation(
      ScanObservation(*r, "range_image", nlohmann::json{{"rows", rows}, {"cols", cols}}.dump()));
  image.z.reserve(r->size());
  bool any = false;
  for (const drivers::RangeReading& reading : *r) {
    image.z.push_back(reading.valid ? static_cast<float>(reading.point.z())
                                    : std::numeric_limits<float>::quiet_NaN());
    any = any || reading.valid;
  }
  if (!any) {
    batch->Fail(FailureKind::kNoReading,
                "no return: every reading of the " + what + " was missing");
    return std::nullopt;
  }
  return image;
}

// --- range.centroid_height -----------------------------------------------------------------

class CentroidHeightSource final : public KnowledgeSource {
 public:
  const Spec& spec() const override { return spec_; }

  // Objects whose position has no measured height yet (it came from a sensor without one).
  std::vector<EntityId> Targets(const State& state) const override {
    std::vector<EntityId> out;
    for (EntityId o : state.EntitiesOfKind(EntityKind::kObject)) {
      const Descriptor* p = state.Current(o, "object.position");
      if (p != nullptr && p->provenance.sensor == "vision") out.push_back(o);
    }
    return out;
  }

  void Run(EntityId object, const State& state, const Devices& devices,
           ActionBatch* batch) override {
    Laser laser;
    if (!OpenLaser(devices, batch, &laser)) return;
    const Descriptor* seen = state.Current(object, "object.position");
    if (seen == nullptr)
      return batch->Fail(FailureKind::kTargetGone,
                         "target vanished: the object has no position any more");
    const Vec3 at = std::get<Vec3>(seen->value);
    const double table = TableZ(state, object);
    Result<drivers::RangeReading> r = ReadPoint(
        laser,
        FlangeFor(laser.mount, Vec3(at.x(), at.y(), WindowHeight(table, table)), -Vec3::UnitZ()));
    laser.SetTime(batch);
    if (!r.ok()) return batch->Fail(FailureOf(r.status()));
    batch->AddObservation(ScanObservation({*r}, "range_point", "{}"));
    if (!r->valid) return batch->Fail(FailureKind::kNoReading, "no return: " + r->invalid_reason);
    PostOptions p = PostOptions::Superseding(seen->id);
    // x and y as vision saw them; z the top measured at that point.
    p.uncertainty.covariance = {2.5e-5, 0, 0, 0, 2.5e-5, 0, 0, 0, 1e-7};
    batch->PostDescriptor(object, "object.position", Vec3(at.x(), at.y(), r->point.z()), p);
  }

 private:
  Spec spec_{"range.centroid_height", "range", {"object.position"}, {"object.position"}};
};

// --- range.surface_type --------------------------------------------------------------------

class SurfaceTypeSource final : public KnowledgeSource {
 public:
  const Spec& spec() const override { return spec_; }

  std::vector<EntityId> Targets(const State& state) const override {
    return ObjectsWithout(state, {"object.position", "object.bbox"}, "object.surface_type");
  }

  void Run(EntityId object, const State& state, const Devices& devices,
           ActionBatch* batch) override {
    Laser laser;
    Box3 box;
    double table = 0;
    if (!OpenOnObject(state, object, devices, batch, &laser, &box, &table)) return;
    // One profile through the box's centre along its longer side, 8 mm beyond it each way,
    // a reading every millimetre.
    const Vec3 c = box.Center(), size = box.Size();
    const Vec2 axis = size.x() >= size.y() ? Vec2::UnitX() : Vec2::UnitY();
    const double half = 0.5 * std::max(size.x(), size.y()) + 0.008;
    const Vec2 a = c.head<2>() - half * axis, b = c.head<2>() + half * axis;
    const int samples = static_cast<int>(std::round(2 * half / 0.001)) + 1;
    Result<Profile> profile =
        ScanDown(*laser.sensor, laser.mount, a, b, WindowHeight(table, box.max().z()), samples);
    laser.SetTime(batch);
    if (!profile.ok()) return batch->Fail(FailureOf(profile.status()));
    batch->AddObservation(ScanObservation(profile->readings, "range_profile", "{}"));
    if (profile->Heights().size() < 4)
      return batch->Fail(FailureKind::kNoReading,
                         "no return: every reading of the profile was missing");
    const LineCount count = CountLineSurfaces(profile->Heights(), profile->Points(), 0.001, table);
    if (count.pieces.empty() && count.steps == 0) {
      return batch->Fail(FailureKind::kTargetGone,
                         "target vanished: the profile found nothing above the table");
    }
    bool planar = false, curved = false;
    for (const ScanPiece& p : count.pieces) (p.surface.type == "curved" ? curved : planar) = true;
    // Steps are faces too steep for the beam to tell; with nothing else seen, planar is the
    // hypothesis (polyhedral objects).
    planar = planar || (!curved && count.steps > 0);
    const std::string type = curved ? (planar ? "planar and curved" : "curved") : "planar";
    PostOptions p;
    p.uncertainty.confidence = 0.85;
    batch->PostDescriptor(object, "object.surface_type", type, p);
  }

 private:
  Spec spec_{
      "range.surface_type", "range", {"object.position", "object.bbox"}, {"object.surface_type"}};
};

// What scan lines measured above the table, joined into groups: readings within 7 mm of one
// another in plan (the lines are 6.35 mm apart) touch, and two groups that a line passes from
// one to the other without meeting the table between them are one (a steep face the beam cannot
// read leaves a gap, not the table).
struct ReadingGroups {
  std::vector<Vec3> points;
  std::vector<int> touching;  // per point: the root of the readings it touches
  std::vector<int> group;     // per point: the root of its group
  // Per point (empty: none): in the box another object's scans measured, no higher than its
  // top (MarkTheirs).
  std::vector<bool> theirs;

  bool Theirs(size_t i) const { return !theirs.empty() && theirs[i]; }

  // The touching readings with the most of them in `area`, not counting another's: their root,
  // -1 for none.
  int CoreIn(const geometry::Box2& area) const {
    std::map<int, size_t> in;
    for (size_t i = 0; i < points.size(); ++i)
      in[touching[i]] += area.Contains(points[i].head<2>()) && !Theirs(i);
    int core = -1;
    size_t most = 0;
    for (const auto& [root, count] : in) {
      if (count > most) most = count, core = root;
    }
    return core;
  }
};

ReadingGroups GroupReadings(const std::vector<std::vector<drivers::RangeReading>>& lines,
                            double table) {
  constexpr double kTableBand = 0.0015;
  ReadingGroups out;
  std::vector<Vec3>& points = out.points;
  std::vector<std::vector<int>> on_line;  // per line: the index of each reading's point, -1 for
                                          // the table, -2 for none
  for (const auto& line : lines) {
    std::vector<int> idx;
    for (const drivers::RangeReading& r : line) {
      if (!r.valid) {
        idx.push_back(-2);
      } else if (r.point.z() <= table + kTableBand) {
        idx.push_back(-1);
      } else {
        idx.push_back(static_cast<int>(points.size()));
        points.push_back(r.point);
      }
    }
    on_line.push_back(std::move(idx));
  }
  const size_t n = points.size();
  std::vector<int> parent(n);
  for (size_t i = 0; i < n; ++i) parent[i] = static_cast<int>(i);
  const auto find = [&](int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  // Cells of 7 mm: a point's neighbours are in its own cell and the eight around it.
  constexpr double kLink = 0.007;
  std::map<std::pair<int, int>, std::vector<int>> cells;
  const auto cell_of = [&](const Vec3& q) {
    return std::pair{static_cast<int>(std::floor(q.x() / kLink)),
                     static_cast<int>(std::floor(q.y() / kLink))};
  };
  for (size_t i = 0; i < n; ++i) cells[cell_of(points[i])].push_back(static_cast<int>(i));
  for (size_t i = 0; i < n; ++i) {
    const auto [cx, cy] = cell_of(points[i]);
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        const auto it = cells.find({cx + dx, cy + dy});
        if (it == cells.end()) continue;
        for (int j : it->second) {
          if (j <= static_cast<int>(i) ||
              (points[i].head<2>() - points[j].head<2>()).norm() > kLink)
            continue;
          parent[find(static_cast<int>(i))] = find(j);
        }
      }
    }
  }
  out.touching.resize(n);
  for (size_t i = 0; i < n; ++i) out.touching[i] = find(static_cast<int>(i));
  for (const std::vector<int>& idx : on_line) {
    int last = -1;
    for (int k : idx) {
      if (k == -1) last = -1;  // the table between
      if (k < 0) continue;
      if (last >= 0) parent[find(last)] = find(k);
      last = k;
    }
  }
  out.group.resize(n);
  for (size_t i = 0; i < n; ++i) out.group[i] = find(static_cast<int>(i));
  return out;
}

// The other objects' boxes, in plan.
std::vector<geometry::Box2> OtherPlans(const State& state, EntityId object) {
  std::vector<geometry::Box2> out;
  for (EntityId o : state.EntitiesOfKind(EntityKind::kObject)) {
    const Descriptor* b = o == object ? nullptr : state.Current(o, "object.bbox");
    if (b == nullptr) continue;
    const Box3 box = std::get<Box3>(b->value);
    out.emplace_back(box.min().head<2>(), box.max().head<2>());
  }
  return out;
}

// The boxes of the other objects that their scans measured (with the height of their tops).
std::map<EntityId, Box3> OthersMeasured(const State& state, EntityId object) {
  std::map<EntityId, Box3> out;
  for (EntityId o : state.EntitiesOfKind(EntityKind::kObject)) {
    const Descriptor* b = o == object ? nullptr : state.Current(o, "object.bbox");
    if (b != nullptr && b->provenance.sensor == "range") out[o] = std::get<Box3>(b->value);
  }
  return out;
}

// Whether `q` lies in `box` in plan, no higher than 2 mm above its top.
bool Under(const Box3& box, const Vec3& q) {
  return geometry::Box2(box.min().head<2>(), box.max().head<2>()).Contains(q.head<2>()) &&
         q.z() <= box.max().z() + 0.002;
}

// Marks the readings of `r` that lie in the box another object's scans measured, no higher than
// its top: that object's, not one the object's own may be chosen from.
void MarkTheirs(const State& state, EntityId object, ReadingGroups* r) {
  const std::map<EntityId, Box3> measured = OthersMeasured(state, object);
  r->theirs.assign(r->points.size(), false);
  for (size_t i = 0; i < r->points.size(); ++i) {
    r->theirs[i] = std::any_of(measured.begin(), measured.end(),
                               [&](const auto& m) { return Under(m.second, r->points[i]); });
  }
}

// What the readings of scan lines read: how many there were, how many the laser returned, how
// many lay at the table (within 1.5 mm) and, of those above it, how many in each of `measured`'s
// boxes (another object's measured box, Under).
struct ReadingTally {
  size_t readings = 0, valid = 0, on_table = 0;
  std::map<EntityId, size_t> theirs;

  size_t Explained() const {
    size_t n = on_table;
    for (const auto& [o, k] : theirs) n += k;
    return n;
  }
  // Half the readings and more returned, 98 % of those at the table or in another's box (the
  // others lost in the shade of something tall beside).
  bool MostlyExplained() const { return 2 * valid >= readings && 50 * Explained() >= 49 * valid; }
};

ReadingTally TallyReadings(const std::vector<std::vector<drivers::RangeReading>>& lines,
                           double table, const std::map<EntityId, Box3>& measured) {
  ReadingTally t;
  for (const auto& line : lines) {
    for (const drivers::RangeReading& r : line) {
      ++t.readings;
      if (!r.valid) continue;
      ++t.valid;
      if (std::abs(r.point.z() - table) <= 0.0015) {
        ++t.on_table;
        continue;
      }
      for (const auto& [o, box] : measured) {
        if (!Under(box, r.point)) continue;
        ++t.theirs[o];
        break;
      }
    }
  }
  return t;
}

// Why the object is no object of its own, or nullopt: what its scans `r` (marked by MarkTheirs)
// measured in its box `own` other objects' scans measured already. Each set of touching
// readings with 30 and more in the box has nine in ten of those in the box an object's scans
// measured, no higher than its top (a tall neighbour's readings beside it may be the most
// there: a set of its own that is not in another's box is the object).
std::optional<std::string> MeasuredBefore(const State& state, EntityId object,
                                          const geometry::Box2& own, const ReadingGroups& r) {
  struct Set {
    size_t in_box = 0, theirs = 0;
  };
  std::map<int, Set> sets;  // by the root of the touching readings
  for (size_t i = 0; i < r.points.size(); ++i) {
    if (!own.Contains(r.points[i].head<2>())) continue;
    Set& set = sets[r.touching[i]];
    ++set.in_box;
    set.theirs += r.Theirs(i);
  }
  size_t readings = 0, theirs = 0;
  for (const auto& [root, set] : sets) {
    if (set.in_box < 30) continue;
    if (10 * set.theirs < 9 * set.in_box) return std::nullopt;
    readings += set.in_box;
    theirs += set.theirs;
  }
  if (readings == 0) return std::nullopt;
  // Named: the object whose measured box holds the most of them.
  EntityId most = 0;
  size_t most_n = 0;
  for (const auto& [o, box] : OthersMeasured(state, object)) {
    size_t n = 0;
    for (size_t i = 0; i < r.points.size(); ++i) {
      n += own.Contains(r.points[i].head<2>()) && sets[r.touching[i]].in_box >= 30 &&
           Under(box, r.points[i]);
    }
    if (n > most_n) most = o, most_n = n;
  }
  return "the laser's scans of its box read object " + std::to_string(most) + " (" +
         std::to_string(theirs) + " of " + std::to_string(readings) +
         " readings in the box its scans measured or another's): the camera saw part of it again";
}

// Whether `q` lies in one of `plans`.
bool InAny(const std::vector<geometry::Box2>& plans, const geometry::Vec2& q) {
  return std::any_of(plans.begin(), plans.end(),
                     [&](const geometry::Box2& p) { return p.Contains(q); });
}

// The object is no object (part of another, or nothing there): its position and box rejected.
void RejectObject(const State& state, EntityId object, const std::string& why, ActionBatch* batch) {
  for (const char* name : {"object.position", "object.bbox"}) {
    if (const Descriptor* d = state.Current(object, name))
      batch->ChangeStatus(d->id, DescriptorStatus::kRejected, why);
  }
}

// The camera's objects, unmeasured still, that the object's readings run on into: the readings
// touching those in its own box go on beyond that box (3 mm and more) into the other's or to
// within 8 mm of it, 10 of them or more. The camera may have seen one object as two there, or its
// box may only be short of the object (the near side of a tall top falls outside its silhouette).
std::vector<EntityId> RunsOnInto(const State& state, EntityId object, const Box3& box,
                                 const ReadingGroups& r) {
  const geometry::Box2 own(box.min().head<2>(), box.max().head<2>());
  const geometry::Box2 near = own.Inflated(0.003);
  const int core = r.CoreIn(own);
  std::vector<EntityId> out;
  for (EntityId o : state.EntitiesOfKind(EntityKind::kObject)) {
    const Descriptor* b = o == object ? nullptr : state.Current(o, "object.bbox");
    if (b == nullptr || b->provenance.sensor != "vision" ||
        state.Current(o, "object.position") == nullptr ||
        !state.Children(o, EntityKind::kSurface).empty())
      continue;
    const Box3 other = std::get<Box3>(b->value);
    // Within 8 mm of it: a strip the camera lost between two parts of one object (a notch's
    // shaded floor) may leave the scans' margin short of the other's box.
    const geometry::Box2 plan =
        geometry::Box2(other.min().head<2>(), other.max().head<2>()).Inflated(0.008);
    size_t in = 0;
    for (size_t i = 0; i < r.points.size(); ++i) {
      const geometry::Vec2 q = r.points[i].head<2>();
      in += r.touching[i] == core && plan.Contains(q) && !near.Contains(q);
    }
    if (in >= 10) out.push_back(o);
  }
  return out;
}

// Grows `box` where the object's readings run on to the end of the scans, `margin` beyond it:
// three readings or more touching those in the box, within 1.5 mm of the scans' end on a side
// and in no other object's box, grow it 30 mm that way, within the workspace's `cell`, and mark
// that side in `grown` ([axis][low side, high side]). The camera's box is the silhouette of
// what it sees bright, on the table: the top of a tall object away from under the camera is
// seen shifted outward, and its near side lies outside. False when the readings end inside on
// every side (or the box is at the workspace's edge there).
bool GrowWhereReadingsRunOn(const State& state, EntityId object, const Box3& cell, double margin,
                            const ReadingGroups& r, Box3* box, bool grown[2][2]) {
  constexpr double kAtEnd = 0.0015, kGrowth = 0.030;
  constexpr int kReadings = 3;
  const geometry::Box2 own(box->min().head<2>(), box->max().head<2>());
  // The object's readings: those touching the most in its box or, with none there (the
  // camera's box of a tall top in a corner of the cell can lie nearly all beside the object),
  // in the margin the scans reach beyond it.
  int core = r.CoreIn(own);
  if (core < 0) core = r.CoreIn(own.Inflated(margin));
  const std::vector<geometry::Box2> others = OtherPlans(state, object);
  int at_end[2][2] = {{0, 0}, {0, 0}};
  for (size_t i = 0; i < r.points.size(); ++i) {
    const geometry::Vec2 q = r.points[i].head<2>();
    if (r.touching[i] != core || InAny(others, q)) continue;
    for (int k = 0; k < 2; ++k) {
      at_end[k][0] += q(k) < box->min()(k) - margin + kAtEnd;
      at_end[k][1] += q(k) > box->max()(k) + margin - kAtEnd;
    }
  }
  Vec3 lo = box->min(), hi = box->max();
  bool any = false;
  for (int k = 0; k < 2; ++k) {
    if (at_end[k][0] >= kReadings && lo(k) - cell.min()(k) > 0.002) {
      lo(k) = std::max(cell.min()(k), lo(k) - kGrowth);
      any = grown[k][0] = true;
    }
    if (at_end[k][1] >= kReadings && cell.max()(k) - hi(k) > 0.002) {
      hi(k) = std::min(cell.max()(k), hi(k) + kGrowth);
      any = grown[k][1] = true;
    }
  }
  if (any) *box = Box3(lo, hi);
  return any;
}

// Whether the scans `r`, which cover `other`'s box, measured it as one with the object whose
// touching readings have the root `core`: 60 % and more of what they read in the other's box
// (1 mm in from its sides) touches the object's readings.
bool OneObject(const ReadingGroups& r, int core, const geometry::Box2& other) {
  const geometry::Box2 inner = other.Inflated(-0.001);
  size_t read = 0, ours = 0;
  for (size_t i = 0; i < r.points.size(); ++i) {
    if (!inner.Contains(r.points[i].head<2>())) continue;
    ++read;
    ours += r.touching[i] == core;
  }
  return read > 0 && 10 * ours >= 6 * read;
}

// Splits the groups of the object's scans: groups of 30 readings or more, 10 mm across, with
// their middle inside the object's box and outside every other object's, are objects: with two
// or more, the largest stays with `object` (`seen` becomes its extent) and each other is posted
// as a new object beside it. False when the scans measured one object in its box; then `stray`
// holds the readings of the groups other than the object's (the edge of a neighbour the lines
// reached into, a speck), which are not the object's. `r` marked by MarkTheirs.
bool Regroup(const State& state, EntityId object, const Box3& box, double table,
             const ReadingGroups& r, Box3* seen, std::vector<Vec3>* stray, ActionBatch* batch) {
  const std::vector<Vec3>& points = r.points;
  const size_t n = points.size();
  if (n < 60) return false;
  std::map<int, std::vector<int>> groups;
  for (size_t i = 0; i < n; ++i) groups[r.group[i]].push_back(static_cast<int>(i));
  const geometry::Box2 own(box.min().head<2>(), box.max().head<2>());
  // The group with the most readings in the object's own box, not counting another's, is the
  // object.
  int main = -1;
  size_t most = 0;
  for (const auto& [root, members] : groups) {
    size_t in = 0;
    for (int i : members) in += own.Contains(points[i].head<2>()) && !r.Theirs(i);
    if (in > most) most = in, main = root;
  }
  const std::vector<geometry::Box2> others = OtherPlans(state, object);
  // Besides the other groups, the readings of the object's own group apart from those it
  // measured in its own box (joined to them only along a line, over a stretch without
  // readings: the shade at the foot of a tall neighbour) that lie in another object's box, or
  // in the box another object's scans measured, no higher than its top: its own box may hold
  // them too (where the camera's boxes overlap, or a box grown over two of the camera's).
  const int core = r.CoreIn(own);
  for (const auto& [root, members] : groups) {
    for (int i : members) {
      const geometry::Vec2 q = points[i].head<2>();
      const bool apart = r.touching[i] != core && (InAny(others, q) || r.Theirs(i));
      if (root != main || apart) stray->push_back(points[i]);
    }
  }
  std::vector<std::vector<int>> big;
  for (auto& [root, members] : groups) {
    Box3 b;
    for (int i : members) b.Extend(points[i]);
    const geometry::Vec2 middle = b.Center().head<2>();
    const bool elsewhere = !own.Contains(middle) || InAny(others, middle);
    if (members.size() >= 30 && b.Size().head<2>().maxCoeff() >= 0.010 && !elsewhere)
      big.push_back(std::move(members));
  }
  if (big.size() < 2) return false;
  std::sort(big.begin(), big.end(), [](const std::vector<int>& a, const std::vector<int>& b) {
    return a.size() > b.size();
  });
  const Entity* ws = state.AncestorOfKind(object, EntityKind::kWorkspace);
  if (ws == nullptr) return false;
  int next = static_cast<int>(state.EntitiesOfKind(EntityKind::kObject).size());
  for (size_t g = 1; g < big.size(); ++g) {
    Box3 b;
    for (int i : big[g]) b.Extend(points[i]);
    EntityRef o = batch->NewEntity(EntityKind::kObject, ws->id, "o" + std::to_string(++next));
    PostOptions pos;
    pos.uncertainty.covariance = {4e-6, 0, 0, 0, 4e-6, 0, 0, 0, 1e-6};
    const Vec3 c = b.Center();
    batch->PostDescriptor(o, "object.position", Vec3(c.x(), c.y(), b.max().z()), pos);
    batch->PostDescriptor(o, "object.bbox",
                          Box3(Vec3(b.min().x() - 0.002, b.min().y() - 0.002, table),
                               Vec3(b.max().x() + 0.002, b.max().y() + 0.002, b.max().z())));
  }
  Box3 mine;
  for (int i : big[0]) mine.Extend(points[i]);
  *seen = mine;
  return true;
}

// --- range.surface_count -------------------------------------------------------------------

class SurfaceCountSource final : public KnowledgeSource {
 public:
  const Spec& spec() const override { return spec_; }

  std::vector<EntityId> Targets(const State& state) const override {
    return ObjectsWithout(state, {"object.position", "object.bbox"}, "object.surface_count");
  }

  void Run(EntityId object, const State& state, const Devices& devices,
           ActionBatch* batch) override {
    Laser laser;
    Box3 box;
    double table = 0;
    if (!OpenOnObject(state, object, devices, batch, &laser, &box, &table)) return;
    const double margin = 0.006, spacing = 0.25 * kInch, step = 0.001;
    const double window = WindowHeight(table, box.max().z());
    // What scans along x and then y measured: the surfaces each line crossed, the line's
    // pieces, its readings, its jumps in height, and the extent of the pieces.
    struct Scans {
      std::vector<int> counts[2];
      std::vector<ScanPiece> pieces;
      std::vector<std::vector<drivers::RangeReading>> lines;
      std::vector<HeightStep> steps;
      Box3 seen;
    };
    // Scans `area` (6 mm beyond it all round) into `out`; false (the action failed) when the
    // laser failed.
    const auto scan = [&](const Box3& area, Scans* out) {
      auto& [counts, pieces, lines, steps, seen] = *out;
      for (int axis = 0; axis < 2; ++axis) {
        const int other = 1 - axis;
        const double lo = area.min()(other) - margin, hi = area.max()(other) + margin;
        const double from = area.min()(axis) - margin, to = area.max()(axis) + margin;
        const int samples = static_cast<int>(std::round((to - from) / step)) + 1;
        std::vector<drivers::RangeReading> all;
        std::vector<double> positions;
        for (double at = lo; at <= hi + 1e-9; at += spacing) {
          positions.push_back(at);
          Vec2 a, b;
          a(axis) = from;
          b(axis) = to;
          a(other) = b(other) = at;
          Result<Profile> profile = ScanDown(*laser.sensor, laser.mount, a, b, window, samples);
          if (!profile.ok()) {
            laser.SetTime(batch);
            batch->Fail(FailureOf(profile.status()));
            return false;
          }
          lines.push_back(profile->readings);
          const std::vector<Vec2> heights = profile->Heights();
          const std::vector<Vec3> on_line = profile->Points();
          for (const HeightStep& h : LineSteps(heights, on_line)) steps.push_back(h);
          LineCount line = CountLineSurfaces(heights, on_line, step, table);
          for (ScanPiece& p : line.pieces) p.line = static_cast<int>(lines.size()) - 1;
          counts[axis].push_back(line.surfaces);
          for (const ScanPiece& p : line.pieces) {
            for (const Vec3& q : p.points) seen.Extend(q);
          }
          pieces.insert(pieces.end(), line.pieces.begin(), line.pieces.end());
          all.insert(all.end(), profile->readings.begin(), profile->readings.end());
        }
        nlohmann::json meta{{"direction", axis == 0 ? "x" : "y"},
                            {"lines", counts[axis].size()},
                            {"samples_per_line", samples},
                            {"at_m", positions},
                            {"surfaces_per_line", counts[axis]}};
        batch->AddObservation(ScanObservation(all, "range_scans", meta.dump()));
      }
      return true;
    };
    Scans scans;
    if (!scan(box, &scans)) return;
    auto& [counts, pieces, lines, steps, seen] = scans;
    laser.SetTime(batch);
    double estimate = EstimateSurfaceCount(counts[0], counts[1]);
    if (estimate == 0 || seen.empty()) {
      // The laser read the table there, and nothing else (half the readings and more, 98 %
      // of those at the table; the others lost in the shade of something tall beside): nothing
      // stands where the camera saw something (the top of a tall object seen shifted outward
      // on the table, which another of the camera's objects holds). The object is no object:
      // its position and box rejected, with the reason.
      const ReadingTally tally = TallyReadings(lines, table, {});
      if (state.Current(object, "object.position") != nullptr && tally.valid > 0 &&
          tally.MostlyExplained()) {
        const std::string why =
            "the laser's scans of its box and 6 mm around read only the table (" +
            std::to_string(tally.on_table) + " of " + std::to_string(tally.readings) +
            " readings, the others lost): nothing stands there";
        return RejectObject(state, object, why, batch);
      }
      return batch->Fail(
          FailureKind::kTargetGone,
          "target vanished: no scan line found anything above the table in the object's box");
    }
    ReadingGroups groups = GroupReadings(lines, table);
    MarkTheirs(state, object, &groups);
    // What the scans measured is another object's, as its own scans measured it (the camera
    // saw a part of a tall object a second time, shifted outward on the table): the object is
    // no object, its position and box rejected with the reason.
    if (std::optional<std::string> why = MeasuredBefore(
            state, object, geometry::Box2(box.min().head<2>(), box.max().head<2>()), groups))
      return RejectObject(state, object, *why, batch);
    // The laser read the table there and, above it, only what another object's scans measured
    // (98 % of the readings; too few above the table for a set of their own): the camera saw a
    // part of that object, or its shadow, as an object (random-convex-1023 o1's 15 faces, a
    // second object of 25 x 50 mm inside its box, 23 of 578 readings above the table, all in
    // the box its scans had measured).
    {
      const ReadingTally tally = TallyReadings(lines, table, OthersMeasured(state, object));
      if (state.Current(object, "object.position") != nullptr && !tally.theirs.empty() &&
          tally.MostlyExplained()) {
        const auto most =
            std::max_element(tally.theirs.begin(), tally.theirs.end(),
                             [](const auto& x, const auto& y) { return x.second < y.second; });
        return RejectObject(
            state, object,
            "the laser's scans of its box and 6 mm around read the table and, above it, only "
            "what object " +
                std::to_string(most->first) + "'s scans measured (" +
                std::to_string(tally.Explained()) + " of " + std::to_string(tally.valid) +
                " readings): the camera saw part of it again",
            batch);
      }
    }
    // The readings run on into the box of an object the camera saw beside this one: the scans
    // look at both boxes, and where they measure the two as one object the other is this one
    // (its position and box rejected, this box grown over it, for scans again).
    if (const std::vector<EntityId> into = RunsOnInto(state, object, box, groups); !into.empty()) {
      Box3 both = box;
      for (EntityId o : into) both.Extend(std::get<Box3>(state.Current(o, "object.bbox")->value));
      Scans both_scans;
      if (!scan(both, &both_scans)) return;
      laser.SetTime(batch);
      ReadingGroups wide = GroupReadings(both_scans.lines, table);
      MarkTheirs(state, object, &wide);
      const int core = wide.CoreIn(geometry::Box2(box.min().head<2>(), box.max().head<2>()));
      Box3 grown = box;
      bool merged = false;
      for (EntityId o : into) {
        const Descriptor* b = state.Current(o, "object.bbox");
        const Box3 other = std::get<Box3>(b->value);
        if (!OneObject(wide, core, geometry::Box2(other.min().head<2>(), other.max().head<2>())))
          continue;
        const std::string why =
            "the laser measured it as one with object " + std::to_string(object);
        RejectObject(state, o, why, batch);
        grown.Extend(other);
        merged = true;
      }
      if (merged) {
        const double top = seen.max().z();
        PostOptions b = PostOptions::Superseding(state.Current(object, "object.bbox")->id);
        batch->PostDescriptor(object, "object.bbox",
                              Box3(Vec3(grown.min().x(), grown.min().y(), table),
                                   Vec3(grown.max().x(), grown.max().y(), top)),
                              b);
        return;  // scanned again in its new box
      }
      // Apart: what the first scans measured is the object's, as it stands.
    }
    // The readings run on to the scans' end: the object goes on beyond the camera's box, which
    // grows that way and is scanned again (three times at most).
    bool grown[2][2] = {{false, false}, {false, false}};
    if (const std::optional<Box3> cell = WorkspaceBounds(state, object)) {
      for (int i = 0;
           i < 3 && GrowWhereReadingsRunOn(state, object, *cell, margin, groups, &box, grown);
           ++i) {
        Scans again;
        if (!scan(box, &again)) return;
        laser.SetTime(batch);
        scans = std::move(again);
        groups = GroupReadings(lines, table);
        MarkTheirs(state, object, &groups);
        estimate = EstimateSurfaceCount(counts[0], counts[1]);
      }
    }
    // What the scans measured falls apart into pieces with the table between them (the
    // camera saw two objects close together as one): the largest piece is this object, each
    // other a new one, with its own box, for its own scans.
    std::vector<Vec3> stray;
    if (Regroup(state, object, box, table, groups, &seen, &stray, batch)) {
      PostOptions b = PostOptions::Superseding(state.Current(object, "object.bbox")->id);
      batch->PostDescriptor(
          object, "object.bbox",
          Box3(Vec3(seen.min().x() - 0.002, seen.min().y() - 0.002, table),
               Vec3(seen.max().x() + 0.002, seen.max().y() + 0.002, seen.max().z())),
          b);
      if (const Descriptor* position = state.Current(object, "object.position")) {
        PostOptions pos = PostOptions::Superseding(position->id);
        pos.uncertainty.covariance = {4e-6, 0, 0, 0, 4e-6, 0, 0, 0, 1e-6};
        const Vec3 c = seen.Center();
        batch->PostDescriptor(object, "object.position", Vec3(c.x(), c.y(), seen.max().z()), pos);
      }
      return;  // scanned again in its new box
    }
    PostOptions count;
    count.uncertainty.confidence = 0.6;  // an approximation, to be verified (section 4.2.2)
    batch->PostDescriptor(object, "object.surface_count", estimate, count);
    // The jumps in height (where the walls inside the outline stand, for range.side_surfaces).
    nlohmann::json jumps = nlohmann::json::array();
    for (const HeightStep& h : steps) {
      jumps.push_back({h.at.x(), h.at.y(), h.high_z, h.low_z, h.toward.x(), h.toward.y()});
    }
    batch->PostDescriptor(object, "object.steps", JsonText{jumps.dump()});

    // Readings apart from the object (a neighbour's edge in the scans' margin) are no part of
    // its surfaces, nor of its box or footprint.
    if (!stray.empty()) {
      const auto key = [](const Vec3& q) { return std::array<double, 3>{q.x(), q.y(), q.z()}; };
      std::set<std::array<double, 3>> apart;
      for (const Vec3& q : stray) apart.insert(key(q));
      for (ScanPiece& p : pieces) {
        std::erase_if(p.points, [&](const Vec3& q) { return apart.count(key(q)) > 0; });
      }
      std::erase_if(pieces, [](const ScanPiece& p) { return p.points.size() < 3; });
      Box3 own;
      for (const ScanPiece& p : pieces) {
        for (const Vec3& q : p.points) own.Extend(q);
      }
      if (!own.empty()) seen = own;
    }
    // The 3-D box: the camera's outline (which sees steep sides the beam cannot) and what the
    // scans measured, from the table up to the highest reading; on a side the camera's box fell
    // short of (grown above), what the scans measured and 2 mm.
    Vec3 lo(box.min().x(), box.min().y(), table), hi(box.max().x(), box.max().y(), seen.max().z());
    for (int k = 0; k < 2; ++k) {
      if (grown[k][0]) lo(k) = seen.min()(k) - 0.002;
      if (grown[k][1]) hi(k) = seen.max()(k) + 0.002;
    }
    Box3 bbox(lo, hi);
    bbox.Extend(Vec3(seen.min().x(), seen.min().y(), table));
    bbox.Extend(Vec3(seen.max().x(), seen.max().y(), seen.max().z()));
    PostOptions b = PostOptions::Superseding(state.Current(object, "object.bbox")->id);
    batch->PostDescriptor(object, "object.bbox", bbox, b);

    // A position without a height (the camera's) becomes 3-D here, so that no separate
    // centroid measurement is needed: x and y the centre of the footprint the scans measured
    // (the area centroid of their outline, which unlike the camera's silhouette has no
    // perspective in it), z the measured surface there.
    const Descriptor* position = state.Current(object, "object.position");
    if (position != nullptr && position->provenance.sensor != "range") {
      std::vector<Vec2> flat;
      std::vector<Vec3> measured;
      for (const ScanPiece& p : pieces) {
        for (const Vec3& q : p.points) flat.push_back(q.head<2>()), measured.push_back(q);
      }
      const geometry::Polygon2 footprint(geometry::ConvexHull(flat));
      if (footprint.size() >= 3 && footprint.Area() > 1e-6) {
        const Vec2 c = footprint.Centroid();
        double best = 0.004, z = 0;
        for (const Vec3& q : measured) {
          const double d = (q.head<2>() - c).norm();
          if (d < best) best = d, z = q.z();
        }
        if (best < 0.004) {
          PostOptions pos = PostOptions::Superseding(position->id);
          pos.uncertainty.covariance = {1e-6, 0, 0, 0, 1e-6, 0, 0, 0, 1e-7};
          batch->PostDescriptor(object, "object.position", Vec3(c.x(), c.y(), z), pos);
        }
      }
    }

    int k = static_cast<int>(state.Children(object, EntityKind::kSurface).size());
    // A piece's end readings may lie on the next face (where the fit gave way): trimmed.
    for (ScanPiece& p : pieces) {
      if (p.points.size() >= 6)
        p.points = std::vector<Vec3>(p.points.begin() + 1, p.points.end() - 1);
    }
    for (const PieceGroup& g : GroupPieces(pieces)) {
      // A face crossed by one line only is too narrow to aim three points at.
      if (g.lines() < 2 || g.points.size() < 8 || KnownSurface(state, object, g.points)) continue;
      EntityRef s = batch->NewEntity(EntityKind::kSurface, object, "s" + std::to_string(++k));
      batch->PostDescriptor(s, "surface.points", Subsample(g.points, 120));
    }
  }

 private:
  Spec spec_{
      "range.surface_count",
      "range",
      {"object.position", "object.bbox"},
      {"object.surface_count", "object.steps", "object.bbox", "object.position", "surface.points"}};
};

// --- range.surface_normal ------------------------------------------------------------------

class SurfaceNormalSource final : public KnowledgeSource {
 public:
  const Spec& spec() const override { return spec_; }

  std::vector<EntityId> Targets(const State& state) const override {
    std::vector<EntityId> out;
    for (EntityId s : state.EntitiesOfKind(EntityKind::kSurface)) {
      // A surface whose plane was folded into another's by the data integration has been
      // measured; a thin object's top is no face for a patch (the pad's imprint takes it).
      const Entity* object = state.AncestorOfKind(s, EntityKind::kObject);
      if (object != nullptr && ThinBox(state, object->id)) continue;
      if (state.Current(s, "surface.points") != nullptr &&
          state.History(s, "surface.plane").empty()) {
        out.push_back(s);
      }
    }
    return out;
  }

  void Run(EntityId surface, const State& state, const Devices& devices,
           ActionBatch* batch) override {
    Laser laser;
    if (!OpenLaser(devices, batch, &laser)) return;
    const Descriptor* pts = state.Current(surface, "surface.points");
    if (pts == nullptr)
      return batch->Fail(FailureKind::kTargetGone,
                         "target vanished: the surface has no measured points any more");
    const std::vector<Vec3>& points = std::get<std::vector<Vec3>>(pts->value);
    if (points.empty())
      return batch->Fail(FailureKind::kTargetGone,
                         "target vanished: the surface has no measured points");
    // The aim: the measured point nearest their centre; the other two along the points'
    // principal directions, at most 0.5 in away and inside their spread.
    Vec2 mean = Vec2::Zero();
    for (const Vec3& p : points) mean += p.head<2>();
    mean /= static_cast<double>(points.size());
    Vec3 aim = points.front();
    for (const Vec3& p : points) {
      if ((p.head<2>() - mean).norm() < (aim.head<2>() - mean).norm()) aim = p;
    }
    Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
    for (const Vec3& p : points) scatter += (p.head<2>() - mean) * (p.head<2>() - mean).transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(scatter /
                                                       static_cast<double>(points.size()));
    const Vec2 u = eig.eigenvectors().col(1), v = eig.eigenvectors().col(0);
    const Vec3 t1(u.x(), u.y(), 0), t2(v.x(), v.y(), 0);
    // The patch must agree with what the scans measured on the surface (four in five of its
    // points within 0.5 mm of the plane): one that reached over an edge onto the next face is
    // measured again, half as wide, twice at most.
    const auto agreement = [&](const Plane& plane) {
      int on = 0;
      for (const Vec3& p : points) on += std::abs(plane.SignedDistance(p)) < 0.0005;
      return static_cast<double>(on) / static_cast<double>(points.size());
    };
    Result<Patch> patch = MeasurePatch(laser, aim, -Vec3::UnitZ(), t1, t2, 0.5 * kInch);
    for (double r = 0.25 * kInch; patch.ok() && agreement(patch->plane) < 0.8 && r > 0.1 * kInch;
         r *= 0.5) {
      patch = MeasurePatch(laser, aim, -Vec3::UnitZ(), t1, t2, r);
    }
    laser.SetTime(batch);
    if (!patch.ok()) return batch->Fail(FailureOf(patch.status()));
    if (agreement(patch->plane) < 0.8) {
      return batch->Fail(
          FailureKind::kNoResult,
          "no plane: the patch measured and the surface's scanned points disagree (" +
              std::to_string(static_cast<int>(100 * agreement(patch->plane))) +
              " % of them within 0.5 mm of it): the surface is smaller than the "
              "patch, or two faces");
    }
    const AlignmentAngles angles = Alignment(patch->plane.normal());
    batch->AddObservation(ScanObservation(
        patch->readings, "range_points",
        nlohmann::json{
            {"baseline_m", patch->baseline_m}, {"d_deg", angles.d_deg}, {"e_deg", angles.e_deg}}
            .dump()));
    batch->PostDescriptor(surface, "surface.plane", patch->plane, PlaneOptions(patch->baseline_m));
  }

 private:
  Spec spec_{
      "range.surface_normal", "range", {"object.position", "surface.points"}, {"surface.plane"}};
};

// --- range.verify_surface ------------------------------------------------------------------

// The beam into a surface with `normal`: along the normal, tilted at most 55 deg from straight
// down (the wrist's limit is 60).
Vec3 BeamInto(const Vec3& normal) {
  Vec3 beam = -normal;
  const double max_tilt = geometry::Radians(55.0);
  const double tilt = std::acos(std::clamp(-beam.z(), -1.0, 1.0));
  if (tilt > max_tilt) {
    Vec3 horizontal(beam.x(), beam.y(), 0);
    horizontal = horizontal.norm() > 1e-9 ? Vec3(horizontal.normalized()) : Vec3(Vec3::UnitX());
    beam = std::sin(max_tilt) * horizontal - std::cos(max_tilt) * Vec3::UnitZ();
  }
  return beam;
}

// Two unit directions in a plane with `normal`, the first level (geometry::PlaneBasis turns
// its first from the x axis for a normal near vertical; the patches keep theirs level).
std::pair<Vec3, Vec3> InPlane(const Vec3& normal) {
  Vec3 t1 = normal.cross(Vec3::UnitZ());
  if (t1.norm() < 1e-6) t1 = Vec3::UnitX();
  t1.normalize();
  return {t1, normal.cross(t1).normalized()};
}

class VerifySurfaceSource final : public KnowledgeSource {
 public:
  const Spec& spec() const override { return spec_; }

  // Surfaces whose plane is a hypothesis from something other than the laser.
  std::vector<EntityId> Targets(const State& state) const override {
    std::vector<EntityId> out;
    for (EntityId s : state.EntitiesOfKind(EntityKind::kSurface)) {
      const Descriptor* p = state.Current(s, "surface.plane");
      // The beam cannot look up at a face turned down (a base).
      if (p != nullptr && p->status == DescriptorStatus::kHypothesized &&
          p->provenance.sensor != "range" && std::get<Plane>(p->value).normal().z() > -0.5) {
        out.push_back(s);
      }
    }
    return out;
  }

  void Run(EntityId surface, const State& state, const Devices& devices,
           ActionBatch* batch) override {
    Laser laser;
    if (!OpenLaser(devices, batch, &laser)) return;
    const Descriptor* hyp = state.Current(surface, "surface.plane");
    if (hyp == nullptr)
      return batch->Fail(FailureKind::kTargetGone,
                         "target vanished: the surface has no plane any more");
    const Plane h = std::get<Plane>(hyp->value);
    const Entity* object = state.AncestorOfKind(surface, EntityKind::kObject);
    // The aim: the surface's measured points' centre, else the object's centre on the plane.
    Vec3 aim = Vec3::Zero();
    if (const Descriptor* pts = state.Current(surface, "surface.points")) {
      const auto& points = std::get<std::vector<Vec3>>(pts->value);
      for (const Vec3& p : points) aim += p;
      if (!points.empty()) aim /= static_cast<double>(points.size());
    } else if (object != nullptr && state.Current(object->id, "object.bbox") != nullptr) {
      aim = h.Project(std::get<Box3>(state.Current(object->id, "object.bbox")->value).Center());
    } else {
      return batch->Fail(FailureKind::kTargetGone,
                         "target vanished: the surface's object has no box");
    }
    aim = h.Project(aim);
    const Vec3 beam = BeamInto(h.normal());
    const auto [t1, t2] = InPlane(h.normal());
    Result<Patch> patch = MeasurePatch(laser, aim, beam, t1, t2, 0.5 * kInch);
    laser.SetTime(batch);
    if (!patch.ok()) return batch->Fail(FailureOf(patch.status()));
    batch->AddObservation(ScanObservation(
        patch->readings, "range_points", nlohmann::json{{"baseline_m", patch->baseline_m}}.dump()));
    const Plane* measured = &patch->plane;
    const double angle_deg = geometry::Degrees(measured->AngleTo(h));
    const double offset_m = std::abs(h.SignedDistance(measured->Project(aim)));
    const bool agrees = angle_deg < 3.0 && offset_m < 0.002;
    batch->AddObservation(
        ScanObservation({}, "verification",
                        nlohmann::json{{"verdict", agrees ? "verified" : "corrected"},
                                       {"angle_deg", angle_deg},
                                       {"offset_m", offset_m}}
                            .dump()));
    PostOptions p = PlaneOptions(patch->baseline_m, DescriptorStatus::kVerified);
    p.supersedes = hyp->id;
    batch->PostDescriptor(surface, "surface.plane", *measured, p);
    const Descriptor* adjacent = state.Current(surface, "surface.adjacent");
    if (agrees && adjacent != nullptr && adjacent->status == DescriptorStatus::kHypothesized) {
      PostOptions a = PostOptions::WithStatus(DescriptorStatus::kVerified);
      a.supersedes = adjacent->id;
      batch->PostDescriptor(surface, "surface.adjacent", adjacent->value, a);
    }
  }

 private:
  Spec spec_{"range.verify_surface",
             "range",
             {"object.position", "object.bbox", "surface.plane"},
             {"surface.plane", "surface.adjacent"}};
};

// --- range.verify_adjacent -----------------------------------------------------------------

// The neighbour the pad hypothesized across a haptic edge (edge.adjacent_plane: orthogonal to
// the traced face) that no surface holds yet, measured: a small patch 10 mm from the edge on
// the hypothesized face, the beam along its normal. A plane that holds the edge (both ends
// within 2.5 mm, its direction within 5 deg, facing within 60 deg of the hypothesis) and lies
// in the object's box is the face there: a new surface, verified, and the hypothesis verified
// (within 3 deg of orthogonal) or superseded by it (farther); one that does not is another face,
// and the hypothesis is rejected. Rated after everything else (rules/scheduling.json), so that it
// measures only what no other measurement found by then.
class VerifyAdjacentSource final : public KnowledgeSource {
 public:
  const Spec& spec() const override { return spec_; }

  std::vector<EntityId> Targets(const State& state) const override {
    std::vector<EntityId> out;
    for (EntityId e : state.EntitiesOfKind(EntityKind::kEdge)) {
      const Descriptor* h = state.Current(e, "edge.adjacent_plane");
      if (h != nullptr && h->status == DescriptorStatus::kHypothesized &&
          state.Current(e, "edge.pose") != nullptr &&
          state.AncestorOfKind(e, EntityKind::kObject) != nullptr)
        out.push_back(e);
    }
    return out;
  }

  void Run(EntityId edge, const State& state, const Devices& devices, ActionBatch* batch) override {
    Laser laser;
    if (!OpenLaser(devices, batch, &laser)) return;
    const Descriptor* hyp = state.Current(edge, "edge.adjacent_plane");
    const Descriptor* pose = state.Current(edge, "edge.pose");
    const Entity* traced = state.entity(edge);
    const Entity* object = state.AncestorOfKind(edge, EntityKind::kObject);
    const Descriptor* face =
        traced != nullptr ? state.Current(traced->parent, "surface.plane") : nullptr;
    if (hyp == nullptr || pose == nullptr || object == nullptr || face == nullptr)
      return batch->Fail(FailureKind::kTargetGone,
                         "target vanished: the edge has no hypothesis, pose or face any more");
    const Plane h = std::get<Plane>(hyp->value);
    const auto& seg = std::get<geometry::Segment3>(pose->value);
    // From the edge onto the hypothesized face, away from the traced one.
    Vec3 onto = seg.Direction().cross(h.normal());
    if (onto.dot(std::get<Plane>(face->value).normal()) > 0) onto = -onto;
    const Vec3 aim = h.Project(seg.Midpoint() + 0.010 * onto);
    const auto [t1, t2] = InPlane(h.normal());
    Result<Patch> patch = MeasurePatch(laser, aim, BeamInto(h.normal()), t1, t2, 0.25 * kInch);
    laser.SetTime(batch);
    if (!patch.ok()) return batch->Fail(FailureOf(patch.status()));
    const double off = std::max(std::abs(patch->plane.SignedDistance(seg.a)),
                                std::abs(patch->plane.SignedDistance(seg.b)));
    const double angle_deg = geometry::Degrees(patch->plane.AngleTo(h));
    // The edge's direction in the plane (within 5 deg): a short edge is near many planes.
    const double skew_deg = geometry::Degrees(
        std::asin(std::min(1.0, std::abs(patch->plane.normal().dot(seg.Direction())))));
    batch->AddObservation(ScanObservation(patch->readings, "range_points",
                                          nlohmann::json{{"baseline_m", patch->baseline_m},
                                                         {"edge_off_m", off},
                                                         {"from_orthogonal_deg", angle_deg}}
                                              .dump()));
    char why[200];
    // A face known only from a patch narrower than 12 mm (MeasurePatch halves it where the
    // wider one did not fit) tilts by a degree or more with the readings' noise: too little to
    // add a face by.
    if (patch->baseline_m < 0.012) {
      std::snprintf(why, sizeof why,
                    "no plane: the face across the haptic edge holds a patch of %.1f mm only, "
                    "not the 12 mm a new face needs",
                    patch->baseline_m * 1000);
      return batch->Fail(FailureKind::kNoResult, why);
    }
    // The face across this object's edge is this object's: a patch outside its box (by more
    // than 3 mm) found another object.
    if (const Descriptor* b = state.Current(object->id, "object.bbox")) {
      const Box3& box = std::get<Box3>(b->value);
      for (const drivers::RangeReading& r : patch->readings) {
        if (box.Size().minCoeff() <= 0 || !r.valid || box.Contains(r.point, 0.003)) continue;
        batch->ChangeStatus(hyp->id, DescriptorStatus::kRejected,
                            "the laser's patch across the haptic edge lies outside the object's "
                            "box: it found another object");
        return;
      }
    }
    if (off > 0.0025 || skew_deg > 5 || angle_deg > 60) {
      std::snprintf(why, sizeof why,
                    "the laser found no face holding the haptic edge: the plane measured "
                    "lies %.1f mm from it, turned %.0f deg across it and %.0f deg from "
                    "orthogonal (at most 2.5 mm, 5 and 60 deg)",
                    off * 1000, skew_deg, angle_deg);
      batch->ChangeStatus(hyp->id, DescriptorStatus::kRejected, why);
      return;
    }
    EntityRef s = batch->NewEntity(EntityKind::kSurface, object->id,
                                   "across haptic edge " + std::to_string(edge));
    batch->PostDescriptor(s, "surface.plane", patch->plane,
                          PlaneOptions(patch->baseline_m, DescriptorStatus::kVerified));
    std::vector<Vec3> points;
    for (const drivers::RangeReading& r : patch->readings) {
      if (r.valid) points.push_back(r.point);
    }
    batch->PostDescriptor(s, "surface.points", points);
    batch->PostDescriptor(s, "surface.adjacent", std::vector<EntityId>{traced->parent},
                          PostOptions::WithStatus(DescriptorStatus::kVerified));
    std::snprintf(why, sizeof why, "measured by the laser, %.1f deg from orthogonal", angle_deg);
    batch->ChangeStatus(
        hyp->id, angle_deg < 3 ? DescriptorStatus::kVerified : DescriptorStatus::kSuperseded, why);
  }

 private:
  Spec spec_{"range.verify_adjacent",
             "range",
             {"object.position", "surface.plane", "edge.pose"},
             {"surface.plane"}};
};

// --- range.side_surfaces -------------------------------------------------------------------

// The faces the downward scans could not see: under each straight side of the outline of what
// they measured, a face is expected standing on the table; the beam, tilted 55 deg toward it,
// measures it as range.surface_normal does (MeasurePatch), half-way up. A measured plane that
// does not face out of that side (more than 40 deg away) or lies more than 8 mm from it hit
// something else and is left out. The base is the table plane under the object, which the
// scans measured around it.
class SideSurfacesSource final : public KnowledgeSource {
 public:
  const Spec& spec() const override { return spec_; }

  // Objects with a box taller than a thin one, a measured plane, and no outline yet.
  std::vector<EntityId> Targets(const State& state) const override {
    std::vector<EntityId> out;
    for (EntityId o : ObjectsWithout(state, {"object.position", "object.bbox"}, "object.outline")) {
      if (std::get<Box3>(state.Current(o, "object.bbox")->value).Size().z() < kMinHeight) continue;
      bool planes = false;
      for (EntityId s : state.Children(o, EntityKind::kSurface)) {
        planes = planes || (state.Current(s, "surface.plane") != nullptr &&
                            state.Current(s, "surface.points") != nullptr);
      }
      if (planes) out.push_back(o);
    }
    return out;
  }

  void Run(EntityId object, const State& state, const Devices& devices,
           ActionBatch* batch) override {
    Laser laser;
    Box3 box;
    double table = 0;
    if (!OpenOnObject(state, object, devices, batch, &laser, &box, &table)) return;
    std::vector<Vec3> points;
    for (EntityId s : state.Children(object, EntityKind::kSurface)) {
      if (const Descriptor* p = state.Current(s, "surface.points")) {
        const auto& v = std::get<std::vector<Vec3>>(p->value);
        points.insert(points.end(), v.begin(), v.end());
      }
    }
    std::vector<Vec2> flat;
    for (const Vec3& p : points) flat.push_back(p.head<2>());
    const std::vector<Vec2> hull = geometry::ConvexHull(flat);
    if (hull.size() < 3)
      return batch->Fail(FailureKind::kTargetGone,
                         "target vanished: too few points measured on the object for an outline");
    nlohmann::json sides = nlohmann::json::array();
    Measuring m{&laser, object, batch, {}, 0, 0};
    m.k = static_cast<int>(state.Children(object, EntityKind::kSurface).size());
    for (EntityId e : state.Children(object, EntityKind::kSurface)) {
      if (const Descriptor* p = state.Current(e, "surface.plane"))
        m.found.push_back(std::get<Plane>(p->value));
    }
    for (const OutlineSide& side : OutlineSides(hull)) {
      nlohmann::json j{{"from", {side.a.x(), side.a.y()}}, {"to", {side.b.x(), side.b.y()}}};
      // The top of the face: the highest measured point near this side.
      double top = table;
      for (const Vec3& p : points) {
        const Vec2 q = p.head<2>() - side.a;
        const double along = q.dot(side.direction), across = q.dot(side.outward);
        if (along > -0.003 && along < side.length_m + 0.003 && across > -0.006)
          top = std::max(top, p.z());
      }
      const Face face{side.Middle(), side.direction, side.outward, side.length_m, table, top};
      if (!m.Measure(face, 55, 0.5, 0.008, &j)) return;
      sides.push_back(j);
    }
    // The walls inside the outline (a U's channel, a step's riser, a notch's sides): where the
    // scan lines stepped down in height well inside the hull, a face stands facing the low
    // side. Each is measured like a side, the beam tilted as far toward it as the material in
    // front of it lets it pass.
    nlohmann::json walls = nlohmann::json::array();
    std::vector<Vec3> obstacles = points;
    for (const Wall& w : InnerWalls(state, object, hull, &obstacles)) {
      nlohmann::json j{
          {"from", {w.a.x(), w.a.y()}}, {"to", {w.b.x(), w.b.y()}}, {"steps", w.steps}};
      // The face goes on beyond its outermost steps, up to a line spacing (6.35 mm) each way.
      const Vec2 direction = (w.b - w.a).normalized();
      const Face face{w.Middle(), direction, w.outward, w.length_m + 0.006, w.floor_z, w.top_z};
      if (std::any_of(m.found.begin(), m.found.end(), [&](const Plane& q) {
            return q.normal().head<2>().dot(w.outward) > std::cos(geometry::Radians(15)) &&
                   std::abs(q.SignedDistance(
                       Vec3(w.Middle().x(), w.Middle().y(), 0.5 * (w.floor_z + w.top_z)))) < 0.003;
          })) {
        j["measured"] = true;
        j["same_face_as_another_side"] = true;
        walls.push_back(j);
        continue;
      }
      // The steepest tilt at which the beam clears what stands in front, aimed half-way up
      // or, when that is blocked, higher (0.7, then 0.85 of the wall's height: over a deep
      // narrow channel a beam within the incidence limit reaches only the wall's upper part);
      // when the beam met something else on its way (what stands beside the corridor the
      // obstacles were taken from), tilted less. At most three tries.
      int tries = 0;
      for (const double at : {0.5, 0.7, 0.85}) {
        const double r = m.Radius(face, at);
        const Vec3 low(face.middle.x(), face.middle.y(),
                       face.floor + at * (face.top - face.floor) - r);
        // Below 28 deg the beam meets the face beyond the 65 deg incidence limit.
        const double clear = std::min(55.0, ClearTilt(obstacles, low, face, r));
        std::vector<double> tilts;
        if (clear >= 28) tilts.push_back(clear);
        if (clear - 15 >= 28) tilts.push_back(clear - 15);
        if (clear > 28) tilts.push_back(28);
        for (const double tilt : tilts) {
          if (tries == 3) break;
          ++tries;
          j["tilt_deg"] = tilt;
          j.erase("why");
          if (!m.Measure(face, tilt, at, 0.005, &j)) return;
          if (j.value("measured", false)) break;
        }
        if (tries > 0) break;
      }
      if (tries == 0) {
        j["measured"] = false;
        j["why"] =
            "the material in front of it leaves the beam no way in within the 65 deg "
            "incidence limit";
      }
      walls.push_back(j);
    }
    laser.SetTime(batch);
    // The base, on the table.
    if (!BaseKnown(state, object, table)) {
      EntityRef base = batch->NewEntity(EntityKind::kSurface, object, "base");
      PostOptions p = PostOptions::WithStatus(DescriptorStatus::kHypothesized);
      p.uncertainty.covariance = {std::pow(geometry::Radians(0.2), 2), 0, 0, 0.0003 * 0.0003};
      batch->PostDescriptor(base, "surface.plane", *Plane::Create(-Vec3::UnitZ(), -table), p);
    }
    nlohmann::json outline{{"table_z", table},
                           {"hull", nlohmann::json::array()},
                           {"sides", sides},
                           {"walls", walls},
                           {"sides_measured", m.measured}};
    for (const Vec2& v : hull) outline["hull"].push_back({v.x(), v.y()});
    batch->PostDescriptor(object, "object.outline", JsonText{outline.dump()});
  }

 private:
  static constexpr double kMinHeight = 0.008;

  // A face standing from `floor` up to `top` under a straight side in plan.
  struct Face {
    Vec2 middle, direction, outward;  // direction and outward unit
    double length_m = 0, floor = 0, top = 0;
  };

  // Measures faces one after another, each found one a new surface of `object`.
  struct Measuring {
    Laser* laser;
    EntityId object;
    ActionBatch* batch;
    std::vector<Plane> found;  // the faces measured, and those the object already had
    int k = 0;                 // surfaces of the object
    int measured = 0;          // faces measured here

    // The patch's radius for a face aimed at `at` of its height.
    static double Radius(const Face& f, double at) {
      const double height = f.top - f.floor;
      return std::min({0.5 * kInch, 0.35 * height, (1 - at) * 0.7 * height, 0.35 * f.length_m});
    }

    // The beam tilted `tilt_deg` toward the face, aimed at `at` of its height: the plane
    // measured there (MeasurePatch), kept when it faces out of the side within 40 deg and lies
    // within `max_off_m` of it. What happened goes into `j`. False when the laser failed in a
    // way that ends the action (the batch has failed).
    bool Measure(const Face& f, double tilt_deg, double at, double max_off_m, nlohmann::json* j) {
      constexpr double deg = geometry::Radians(1);  // radians per degree
      const double height = f.top - f.floor;
      if (height < kMinHeight) {
        (*j)["measured"] = false;
        (*j)["why"] = "too low to aim at";
        return true;
      }
      const Vec3 out(f.outward.x(), f.outward.y(), 0), along(f.direction.x(), f.direction.y(), 0);
      const Vec2 m = f.middle + 0.0015 * f.outward;
      const Vec3 aim(m.x(), m.y(), f.floor + at * height);
      const Vec3 beam = -std::sin(tilt_deg * deg) * out - std::cos(tilt_deg * deg) * Vec3::UnitZ();
      Result<Patch> patch = MeasurePatch(*laser, aim, beam, along, Vec3::UnitZ(), Radius(f, at));
      if (!patch.ok()) {
        if (patch.status().code() == StatusCode::kAborted ||
            patch.status().code() == StatusCode::kDeadlineExceeded ||
            patch.status().code() == StatusCode::kUnavailable) {
          laser->SetTime(batch);
          batch->Fail(FailureOf(patch.status()));
          return false;
        }
        (*j)["measured"] = false;
        (*j)["why"] = FailureOf(patch.status()).reason;
        return true;
      }
      const Plane& plane = patch->plane;
      const double off_deg = std::acos(std::clamp(plane.normal().dot(out), -1.0, 1.0)) / deg;
      const double off_m = std::abs(plane.SignedDistance(Vec3(m.x(), m.y(), aim.z())));
      if (off_deg > 40 || off_m > max_off_m) {
        (*j)["measured"] = false;
        (*j)["why"] = "the beam met something else: a plane " + std::to_string(off_deg) +
                      " deg from facing out, " + std::to_string(off_m * 1000) + " mm from the side";
        return true;
      }
      // Two sides of the outline can lie on one face (the hull bends along a long edge).
      const auto same = [&](const Plane& q) {
        return q.AngleTo(plane) < 3 * deg && std::abs(q.offset() - plane.offset()) < 0.002;
      };
      if (std::any_of(found.begin(), found.end(), same)) {
        (*j)["measured"] = true;
        (*j)["same_face_as_another_side"] = true;
        return true;
      }
      found.push_back(plane);
      batch->AddObservation(
          ScanObservation(patch->readings, "range_points",
                          nlohmann::json{{"baseline_m", patch->baseline_m}, {"side", *j}}.dump()));
      std::vector<Vec3> on;
      for (const drivers::RangeReading& reading : patch->readings) {
        if (reading.valid && std::abs(plane.SignedDistance(reading.point)) < 0.00025)
          on.push_back(reading.point);
      }
      EntityRef s = batch->NewEntity(EntityKind::kSurface, object, "s" + std::to_string(++k));
      batch->PostDescriptor(s, "surface.plane", plane, PlaneOptions(patch->baseline_m));
      batch->PostDescriptor(s, "surface.points", on);
      (*j)["measured"] = true;
      (*j)["normal"] = {plane.normal().x(), plane.normal().y(), plane.normal().z()};
      ++measured;
      return true;
    }
  };

  // The walls the coarse scans stepped down across (object.steps), longest first, that stand
  // well inside the hull (3 mm and more from its sides; the scans also cross a neighbour's), at
  // least 5 mm long and kMinHeight high; at most eight. The steps' upper readings are added to
  // `obstacles`.
  static std::vector<Wall> InnerWalls(const State& state, EntityId object,
                                      const std::vector<Vec2>& hull, std::vector<Vec3>* obstacles) {
    std::vector<Wall> out;
    const Descriptor* d = state.Current(object, "object.steps");
    if (d == nullptr) return out;
    const nlohmann::json j = nlohmann::json::parse(std::get<JsonText>(d->value).text, nullptr,
                                                   /*allow_exceptions=*/false);
    if (!j.is_array()) return out;
    std::vector<HeightStep> steps;
    for (const nlohmann::json& e : j) {
      if (!e.is_array() || e.size() != 6) continue;
      bool numbers = true;
      for (const nlohmann::json& x : e) numbers = numbers && x.is_number();
      if (!numbers) continue;
      HeightStep h;
      h.at = Vec2(e[0].get<double>(), e[1].get<double>());
      h.high_z = e[2].get<double>();
      h.low_z = e[3].get<double>();
      h.toward = Vec2(e[4].get<double>(), e[5].get<double>());
      if (h.toward.norm() < 0.5) continue;
      h.toward.normalize();
      steps.push_back(h);
      // The upper reading was up to half a millimetre back from the step.
      const Vec2 up = h.at - 0.0005 * h.toward;
      obstacles->push_back(Vec3(up.x(), up.y(), h.high_z));
    }
    const size_t n = hull.size();
    const geometry::Polygon2 outline(hull);
    for (const Wall& w : WallsFromSteps(steps)) {
      double edge = std::numeric_limits<double>::infinity();
      for (size_t i = 0; i < n; ++i)
        edge = std::min(edge, geometry::SegmentDistance(w.Middle(), hull[i], hull[(i + 1) % n]));
      if (outline.Contains(w.Middle()) && edge > 0.003 && w.length_m >= 0.005 &&
          w.top_z - w.floor_z >= kMinHeight)
        out.push_back(w);
    }
    std::sort(out.begin(), out.end(),
              [](const Wall& a, const Wall& b) { return a.length_m > b.length_m; });
    if (out.size() > 8) out.resize(8);
    return out;
  }

  // The largest tilt from straight down, in degrees, at which beams aimed at the face's
  // middle, from `low` up, pass 1 mm above every obstacle in front of it (from 1.5 mm out, the
  // face's own top edge left out; within the patch's width and 1 mm more to either side); 90
  // when nothing stands in front.
  static double ClearTilt(const std::vector<Vec3>& obstacles, const Vec3& low, const Face& f,
                          double r) {
    double best = 90;
    for (const Vec3& p : obstacles) {
      const Vec2 q = p.head<2>() - low.head<2>();
      const double ahead = q.dot(f.outward), aside = std::abs(q.dot(f.direction));
      const double rise = p.z() + 0.001 - low.z();
      if (ahead < 0.0015 || aside > r + 0.001 || rise <= 0) continue;
      best = std::min(best, geometry::Degrees(std::atan2(ahead, rise)));
    }
    return best;
  }

  // Whether a surface of the object already lies on the table plane, facing down.
  static bool BaseKnown(const State& state, EntityId object, double table) {
    for (EntityId s : state.Children(object, EntityKind::kSurface)) {
      const Descriptor* p = state.Current(s, "surface.plane");
      if (p == nullptr) continue;
      const Plane& pl = std::get<Plane>(p->value);
      if (pl.normal().z() < -0.99 && std::abs(pl.offset() + table) < 0.002) return true;
    }
    return false;
  }

  Spec spec_{"range.side_surfaces",
             "range",
             {"object.position", "object.bbox", "surface.plane"},
             {"object.outline", "surface.plane", "surface.points"}};
};

// --- range.view_faces ----------------------------------------------------------------------

// The model-driven verification (the reference's hypothesise-and-verify of section 5.3, made
// general): the data integration lists the faces of an object's model that no sensor measured
// (the bounding box closes the model there) and those measured once but not verified
// (object.verification "faces"). This takes the first one that no view has covered and looks
// at it from the direction, of those that meet it within the incidence limit, that sees the
// most of the listed faces (by area, the more squarely the better): a range image over their
// corners and a margin, in as many depth layers as they span along the beam. The image's planar
// patches (region growing under the laser's noise, so never across an edge) are the object's
// faces there. A patch on a known surface (its plane within 4 deg and 1.5 mm, or the surface's
// own measured points on the patch's plane) verifies it, with the plane the patch measured; a
// new one is a new surface, verified when it faces as a listed face did (the face was there).
// What each view saw, or why it could not be taken (which limit, by how much), is kept on the
// object (object.views), so that no face is looked at twice from the same side.
class ViewFacesSource final : public KnowledgeSource {
 public:
  const Spec& spec() const override { return spec_; }

  std::vector<EntityId> Targets(const State& state) const override {
    std::vector<EntityId> out;
    for (EntityId o : state.EntitiesOfKind(EntityKind::kObject)) {
      if (const Descriptor* c = state.Current(o, "object.category")) {
        const std::string& category = std::get<std::string>(c->value);
        if (category == "thin" || category == "compliant") continue;
      }
      if (ThinBox(state, o)) continue;
      if (Views(state, o).size() < kMaxViewsOfAnObject && !Pending(state, o).empty())
        out.push_back(o);
    }
    return out;
  }

  void Run(EntityId object, const State& state, const Devices& devices,
           ActionBatch* batch) override {
    Laser laser;
    Box3 box;
    double table = 0;
    if (!OpenOnObject(state, object, devices, batch, &laser, &box, &table)) return;
    const std::vector<FaceToView> pending = Pending(state, object);
    if (pending.empty())
      return batch->Fail(FailureKind::kTargetGone,
                         "target vanished: no face of the model waits for a view");
    const FaceToView& first = pending.front();
    nlohmann::json view = {
        {"face", {{"point", Json(first.point)}, {"normal", Json(first.normal)}}}};
    if (first.across != 0) view["face"]["across"] = first.across;
    // A face a wide view covered and left unsettled is looked at alone, every millimetre; a
    // side of the box such a look found nothing new on, again from 40 deg to either side (a
    // face under an overhang is seen only from near its own direction, which the box's axes
    // need not be).
    const nlohmann::json views = Views(state, object);
    const Coverage coverage = CoveredBy(first, views);
    // A part of a face is looked at alone from the first (a wide view is aimed at faces the
    // model has, not at what may hide there).
    const bool focused = coverage != Coverage::kNone || first.part || first.across != 0;
    const int looks = coverage == Coverage::kAimed ? AimedLooks(first, views) : 0;
    FaceViewOptions options;
    if (first.part) {
      options.max_tilt_rad = options.part_max_tilt_rad;
      options.max_incidence_rad = options.part_max_incidence_rad;
    }
    if (focused) {
      options.step_m = 0.001;
      options.max_cells = 60;
      view["focused"] = true;
    }

    // The directions that meet the first face, best first: those that see the most of the
    // listed faces, weighted by area and by how squarely.
    std::string why;
    const std::vector<Solid> solids = OtherSolids(state, object);
    std::vector<Vec3> beams = CandidateBeams(first, options);
    // The beam tilted as far as the wrist lets it, turned `turn_rad`, first of the candidates.
    // For a part, the limit is the flange's, and the beam the laser's through the calibrated
    // mount (a little turned from the flange's axis): first the beam whose flange is at the
    // wrist's very limit (a face that only a beam at the limit meets within the laser's
    // incidence); where the arm's check refuses it, the beam at the limit, then 0.5 deg inside.
    const auto flange_tilt = [&](const Vec3& beam) {
      const Pose f = FlangeFor(laser.mount, Vec3::Zero(), beam);
      return std::acos(std::clamp(f.Rotate(Vec3::UnitZ()).dot(-Vec3::UnitZ()), -1.0, 1.0));
    };
    const auto at_the_limit_first = [&](double turn_rad) {
      std::vector<Vec3> limit;
      if (first.part) {
        FaceViewOptions wider = options;
        wider.max_tilt_rad += geometry::Radians(2);
        double tilt = options.max_tilt_rad;
        for (int k = 0; k < 3; ++k) {
          const Vec3 b = BeamFor(first, wider, tilt, turn_rad, nullptr);
          if (b.norm() < 0.5) break;
          tilt += options.max_tilt_rad - kFlangeMarginRad - flange_tilt(b);
        }
        const Vec3 b = BeamFor(first, wider, tilt, turn_rad, nullptr);
        if (b.norm() > 0.5) limit.push_back(b);
      }
      for (const double tilt :
           {options.max_tilt_rad, options.max_tilt_rad - options.part_inside_tilt_rad}) {
        const Vec3 b = BeamFor(first, options, tilt, turn_rad, nullptr);
        if (b.norm() > 0.5) limit.push_back(b);
        if (!first.part) break;
      }
      beams.insert(beams.begin(), limit.begin(), limit.end());
    };
    // What hides in a part of a face that nothing measured is a face turned farther from the
    // sensor than the one around it (an undercut below a side).
    if (first.part) at_the_limit_first(0);
    // A turned look: 40 deg to the one side, then the other; where the arm cannot take the
    // beam so far turned (a face near the cell's edge), 30 and then 20 deg (not the direction
    // of the looks before, which found nothing new: where none of the three can be taken, the
    // look is not). Each call puts its beams first: the smallest turn goes in first, so that
    // 40 deg is tried first.
    if (looks > 0) {
      // The turn no look aimed at the face took yet (the part a view is for may move a few
      // millimetres as the model grows, and count fewer looks before it than there were).
      std::set<double> taken;
      for (const nlohmann::json& w : views) {
        if (w.is_object() && w.contains("face") && w["face"].is_object() && AimedAt(w, first))
          taken.insert(w.value("turn_deg", 0.0));
      }
      // For a part, of the two sides first the one from which more of it is clear of the
      // other objects (an undercut facing a neighbour; generated convex objects 90 -> 91 %
      // exact). Not the order of the directions for the first look: a beam clear of a
      // neighbour off the wrist's limit meets an undercut beyond the incidence limit (90 -> 89).
      const auto clear_at = [&](double turn_deg) {
        const Vec3 b =
            BeamFor(first, options, options.max_tilt_rad, geometry::Radians(turn_deg), nullptr);
        return b.norm() < 0.5 ? 0.0 : ClearShare(first, b, solids, kReachM);
      };
      double turn_deg = !taken.count(40.0) ? 40 : (!taken.count(-40.0) ? -40 : 0);
      if (first.part && !taken.count(40.0) && !taken.count(-40.0)) {
        // Each side's beam 20 deg turned meets the face within the incidence limit wherever
        // the one 40 deg turned does.
        if (clear_at(-20) > clear_at(20)) turn_deg = -40;
      }
      if (turn_deg == 0) {
        view["outcome"] = "impossible";
        view["reason"] = "looked at along it and turned 40 deg to either side already";
        laser.SetTime(batch);
        return Record(state, object, view, batch);
      }
      // Turned or not taken: the unturned directions are the looks before.
      beams.clear();
      for (const double share : {0.5, 0.75, 1.0})
        at_the_limit_first(geometry::Radians(share * turn_deg));
      view["turn_deg"] = turn_deg;
    }
    if (beams.empty()) {
      (void)BeamFor(first, options, options.max_tilt_rad, 0, &why);
      view["outcome"] = "impossible";
      view["reason"] = why;
      laser.SetTime(batch);
      return Record(state, object, view, batch);
    }
    std::vector<std::pair<double, size_t>> order;
    for (size_t i = 0; i < beams.size(); ++i) {
      double score = 0;
      for (const FaceToView& f : pending) {
        const double inc = Incidence(beams[i], f.normal);
        if (inc <= options.max_incidence_rad) score += f.area_m2 * std::cos(inc);
      }
      order.emplace_back(-score, i);
    }
    if (!focused) std::stable_sort(order.begin(), order.end());
    // The arm at the first layer's corner of `p`: the flange as the beam needs it, or, the
    // laser sitting off the flange's axis, for a part turned about the beam so that the flange
    // goes above it, clear of what it met (an object's edge under a steep beam).
    const auto move_to = [&](const FaceView& p, const Vec3& corner, Pose* start) {
      *start = FlangeFor(laser.mount, corner, p.beam);
      Status moved = MoveClear(laser, box, table, *start);
      const Vec3 up = Vec3::UnitZ() - Vec3::UnitZ().dot(p.beam) * p.beam;
      if (first.part && !moved.ok() && FailureOf(moved).kind != FailureKind::kAborted &&
          up.norm() > 0.1) {
        const Pose raised = FlangeFor(laser.mount, corner, p.beam, -up.normalized());
        if (Status again = MoveClear(laser, box, table, raised);
            again.ok() || FailureOf(again).kind == FailureKind::kAborted) {
          *start = raised;
          moved = again;
        }
      }
      return moved;
    };
    // The first direction whose grid the arm reaches and whose first corner it gets to; where
    // the way there is blocked (a neighbour in the tool's way), the next, three at most.
    FaceView plan;
    bool planned = false;
    Pose start;
    std::string blocked;
    int tries = 0;
    const auto try_beams = [&](const std::vector<Vec3>& in_order, int most) -> Status {
      int tried = 0;
      for (size_t k = 0; k < in_order.size() && k < 12 && !planned && tried < most; ++k) {
        const Vec3& beam = in_order[k];
        std::vector<FaceToView> seen;
        for (const FaceToView& f : pending) {
          if (Incidence(beam, f.normal) <= options.max_incidence_rad && (!focused || &f == &first))
            seen.push_back(f);
        }
        const FaceView p = PlanView(seen, beam, options);
        std::string unreachable;
        if (!GridReachable(laser, p, &unreachable)) {
          if (why.empty()) why = unreachable;
          continue;
        }
        const Status moved = move_to(p, p.corners[0], &start);
        if (moved.ok()) {
          plan = p;
          planned = true;
        } else if (FailureOf(moved).kind == FailureKind::kAborted) {
          return moved;
        } else {
          blocked = FailureOf(moved).reason;
          ++tried;
          ++tries;
          view["beam"] = Json(p.beam);  // the last direction tried, for the coverage of faces
          view["corner"] = Json(p.corners[0]);
          view["along_row"] = Json(p.along_row);
          view["along_col"] = Json(p.along_col);
        }
      }
      return Status::Ok();
    };
    std::vector<Vec3> in_order;
    for (const auto& [score, i] : order) in_order.push_back(beams[i]);
    Status aborted = try_beams(in_order, 3);
    // A first look at a box's side or a part whose every direction a neighbour blocks: turned
    // 40 deg to either side, in the same action (a neighbour before a face blocks the
    // directions along it, not those turned; as turned looks of their own, each an action that
    // found nothing, they would end the object's exploration for want of progress first).
    if (aborted.ok() && !planned && !blocked.empty() && looks == 0 &&
        (first.surface == 0 || first.part)) {
      for (const double turn_deg : {40.0, -40.0}) {
        const Vec3 b =
            BeamFor(first, options, options.max_tilt_rad, geometry::Radians(turn_deg), nullptr);
        if (b.norm() < 0.5 || planned) continue;
        aborted = try_beams({b}, 1);
        if (!aborted.ok()) break;
        if (planned) view["turn_deg"] = turn_deg;
      }
    }
    if (!aborted.ok()) {
      laser.SetTime(batch);
      return batch->Fail(FailureOf(aborted));
    }
    if (tries > 0) view["blocked_directions"] = tries;
    if (!planned) {
      view["outcome"] = blocked.empty() ? "unreachable" : "blocked";
      view["reason"] = blocked.empty() ? why : blocked;
      laser.SetTime(batch);
      return Record(state, object, view, batch);
    }
    view["beam"] = Json(plan.beam);
    view["corner"] = Json(plan.corners[0]);
    view["along_row"] = Json(plan.along_row);
    view["along_col"] = Json(plan.along_col);
    view["rows"] = plan.rows;
    view["cols"] = plan.cols;
    view["layers"] = plan.corners.size();

    // The readings, layer by layer; each reading the nearest surface any layer saw.
    PointGrid grid;
    grid.rows = plan.rows;
    grid.cols = plan.cols;
    grid.toward_sensor = -plan.beam;
    const size_t cells = static_cast<size_t>(plan.rows) * plan.cols;
    grid.points.assign(cells, Vec3::Zero());
    grid.valid.assign(cells, false);
    std::vector<drivers::RangeReading> all;
    for (size_t layer = 0; layer < plan.corners.size(); ++layer) {
      // A deeper layer the arm cannot get to (the tool nearer the object, a neighbour in its
      // way): what the layers before read is the view's (they were all of it, discarded, on
      // random-concave-1006's notch end).
      if (layer > 0) {
        const Status moved = move_to(plan, plan.corners[layer], &start);
        if (!moved.ok()) {
          const blackboard::Failure failure = FailureOf(moved);
          if (failure.kind == FailureKind::kAborted) {
            laser.SetTime(batch);
            return batch->Fail(failure);
          }
          view["layers"] = layer;
          view["blocked_layers"] = {{"layers", plan.corners.size() - layer},
                                    {"reason", failure.reason}};
          break;
        }
      }
      Result<std::vector<drivers::RangeReading>> r = RetryOnTimeout([&] {
        return laser.sensor->Grid(start, plan.along_row, plan.along_col, plan.rows, plan.cols);
      });
      if (!r.ok()) {
        laser.SetTime(batch);
        return batch->Fail(FailureOf(r.status()));
      }
      for (size_t i = 0; i < cells && i < r->size(); ++i) {
        if (grid.valid[i] || !(*r)[i].valid) continue;
        grid.valid[i] = true;
        grid.points[i] = (*r)[i].point;
      }
      all.insert(all.end(), r->begin(), r->end());
    }
    laser.SetTime(batch);
    batch->AddObservation(ScanObservation(all, "range_view", view.dump()));
    Interpret(state, object, box, table, grid, plan, pending, &view, batch);
    Suspect(state, object, table, grid, first, views, &view);
    Record(state, object, view, batch);
  }

 private:
  static constexpr size_t kMinPoints = 20;
  static constexpr double kMountTiltRad = 0.0087;
  static constexpr double kFlangeMarginRad = 1e-4;  // inside the wrist's limit, for rounding
  static constexpr double kReadDistanceM = 0.1;     // from the laser's window to what it reads
  // How far from a face the way to the laser must be clear: its standoff and measuring range.
  static constexpr double kReachM = 0.14;

  // The planes of a convex object's model (object.model "planes"); none for an object not
  // called convex or without a model.
  static std::vector<Plane> ConvexModelPlanes(const State& state, EntityId object) {
    std::vector<Plane> out;
    const Descriptor* category = state.Current(object, "object.category");
    const Descriptor* model = state.Current(object, "object.model");
    if (category == nullptr || std::get<std::string>(category->value) != "convex" ||
        model == nullptr)
      return out;
    const nlohmann::json m =
        nlohmann::json::parse(std::get<JsonText>(model->value).text, nullptr, false);
    if (!m.is_object() || !m.contains("planes") || !m["planes"].is_array()) return out;
    for (const nlohmann::json& p : m["planes"]) {
      if (!p.is_object() || !p.contains("offset") || !p["offset"].is_number()) continue;
      Result<Plane> plane =
          Plane::Create(ToVec(p.value("normal", nlohmann::json())), p["offset"].get<double>());
      if (plane.ok()) out.push_back(*plane);
    }
    return out;
  }

  // The other objects as solids: a convex object's model (its planes and the table), any
  // other's box.
  static std::vector<Solid> OtherSolids(const State& state, EntityId object) {
    std::vector<Solid> out;
    for (EntityId o : state.EntitiesOfKind(EntityKind::kObject)) {
      if (o == object) continue;
      Solid solid = ConvexModelPlanes(state, o);
      const Descriptor* b = state.Current(o, "object.bbox");
      if (solid.size() < 4 && b != nullptr) {
        solid.clear();
        const geometry::ConvexPolytope box =
            geometry::ConvexPolytope::FromBox(std::get<Box3>(b->value));
        for (const geometry::ConvexPolytope::Face& f : box.faces()) solid.push_back(f.plane);
      }
      if (solid.size() >= 4) out.push_back(std::move(solid));
    }
    return out;
  }

  static nlohmann::json Json(const Vec3& v) { return {v.x(), v.y(), v.z()}; }

  // A known surface's points after a view measured it on `plane`: those it had that lie on the
  // plane (a patch that reached over an edge had some off it), and the view's, `on`.
  static void PostPoints(const State& state, EntityId surface, const Plane& plane,
                         const std::vector<Vec3>& on, ActionBatch* batch) {
    std::vector<Vec3> points = Subsample(on, 60);
    const Descriptor* pts = state.Current(surface, "surface.points");
    if (pts != nullptr) {
      for (const Vec3& x : std::get<std::vector<Vec3>>(pts->value)) {
        if (std::abs(plane.SignedDistance(x)) < 0.001) points.push_back(x);
      }
    }
    batch->PostDescriptor(surface, "surface.points", points,
                          pts != nullptr ? PostOptions::Superseding(pts->id) : PostOptions{});
  }

  static Vec3 ToVec(const nlohmann::json& j) {
    return j.is_array() && j.size() == 3 && j[0].is_number() && j[1].is_number() && j[2].is_number()
               ? Vec3(j[0].get<double>(), j[1].get<double>(), j[2].get<double>())
               : Vec3(Vec3::Zero());
  }

  static nlohmann::json Views(const State& state, EntityId object) {
    const Descriptor* p = state.Current(object, "object.views");
    if (p == nullptr) return nlohmann::json::array();
    nlohmann::json j = nlohmann::json::parse(std::get<JsonText>(p->value).text, nullptr, false);
    return j.is_array() ? j : nlohmann::json::array();
  }

  // Table readings of a look at a part of a face that lie inside the object's convex model (2 mm
  // and more inside each of its faces but the base, and outside the faces the look found) say
  // that the model is too big there: a face it misses meets the table along the line that bounds
  // them on the object's side (FootOfMissingFace, within 75 deg of the part's face). Each group
  // of them (readings within 3 mm of one another) suspects such a face, kept with the view
  // (object.views "suspected_faces") for looks of its own: its normal a guess, 30 deg below the
  // horizontal (the look is at the wrist's limit along the foot whatever the slope), its corners
  // those of the face the plane through the foot would cut off the model (CutOfTheModel). Not a
  // face turned less than 8 deg from the part's (the look
  // at the part would have met it), nor one that a view already suspected (its foot within
  // 10 deg and 15 mm). From other views than a part's, such readings suspected faces where the
  // box only closed the model (generated convex objects 72 -> 69 % exact).
  static void Suspect(const State& state, EntityId object, double table, const PointGrid& grid,
                      const FaceToView& first, const nlohmann::json& views, nlohmann::json* view) {
    if (!first.part) return;
    // The model's planes but its base (the table closes the model below).
    std::vector<Plane> planes = ConvexModelPlanes(state, object);
    std::erase_if(planes, [](const Plane& p) { return p.normal().z() <= -0.99; });
    std::vector<Plane> found;
    for (const nlohmann::json& f : view->value("new_surfaces", nlohmann::json::array())) {
      Result<Plane> plane =
          Plane::Create(ToVec(f.value("normal", nlohmann::json())), f.value("offset", 0.0));
      if (plane.ok()) found.push_back(*plane);
    }
    const Vec3 side(first.normal.x(), first.normal.y(), 0);
    if (planes.empty() || side.norm() < 0.3) return;
    const double azimuth = std::atan2(side.y(), side.x());
    std::vector<Vec3> inside;
    for (size_t i = 0; i < grid.points.size(); ++i) {
      const Vec3& x = grid.points[i];
      if (!grid.valid[i] || std::abs(x.z() - table) > 0.0015) continue;
      if (std::all_of(planes.begin(), planes.end(),
                      [&](const Plane& p) { return p.SignedDistance(x) < -0.002; }) &&
          std::none_of(found.begin(), found.end(),
                       [&](const Plane& p) { return p.SignedDistance(x) > -0.002; }))
        inside.push_back(x);
    }
    // The groups: readings within 3 mm of one another.
    std::vector<int> group(inside.size(), -1);
    int groups = 0;
    for (size_t start = 0; start < inside.size(); ++start) {
      if (group[start] >= 0) continue;
      std::vector<size_t> stack = {start};
      group[start] = groups;
      while (!stack.empty()) {
        const size_t k = stack.back();
        stack.pop_back();
        for (size_t l = 0; l < inside.size(); ++l) {
          if (group[l] < 0 && (inside[l] - inside[k]).squaredNorm() < 0.003 * 0.003) {
            group[l] = groups;
            stack.push_back(l);
          }
        }
      }
      ++groups;
    }
    nlohmann::json suspected = nlohmann::json::array();
    for (int g = 0; g < groups; ++g) {
      std::vector<Vec3> readings;
      for (size_t k = 0; k < inside.size(); ++k) {
        if (group[k] == g) readings.push_back(inside[k]);
      }
      const std::optional<FootLine> foot = FootOfMissingFace(readings, azimuth);
      if (!foot) continue;
      const double turn = std::remainder(foot->azimuth_rad - azimuth, 2 * M_PI);
      if (std::abs(turn) < geometry::Radians(8)) continue;
      const Vec3 mid = (foot->a + foot->b) / 2;
      bool known = false;
      for (const nlohmann::json& w : views) {
        if (!w.is_object() || !w.contains("suspected_faces")) continue;
        for (const nlohmann::json& f : w["suspected_faces"]) {
          const Vec3 n = ToVec(f.value("normal", nlohmann::json()));
          const Vec3 at = ToVec(f.value("foot", nlohmann::json()));
          known = known || (std::abs(std::remainder(std::atan2(n.y(), n.x()) - foot->azimuth_rad,
                                                    2 * M_PI)) < geometry::Radians(10) &&
                            (at - mid).norm() < 0.015);
        }
      }
      if (known) continue;
      const double down = geometry::Radians(30);
      const Vec3 out(std::cos(foot->azimuth_rad), std::sin(foot->azimuth_rad), 0);
      const Vec3 normal = std::cos(down) * out - std::sin(down) * Vec3::UnitZ();
      Box3 around(mid, mid);
      for (const Vec3& c : first.corners) around.Extend(c);
      std::vector<Vec3> corners =
          CutOfTheModel(planes, table, *Plane::Create(normal, normal.dot(mid)), around);
      double area = 0;
      if (corners.size() >= 3) {
        area = geometry::PolygonArea(corners);
      } else {
        corners = {foot->a, foot->b};
        corners.insert(corners.end(), first.corners.begin(), first.corners.end());
        area = first.area_m2;
      }
      Vec3 centre = Vec3::Zero();
      nlohmann::json list = nlohmann::json::array();
      for (const Vec3& c : corners) {
        centre += c / static_cast<double>(corners.size());
        list.push_back(Json(c));
      }
      suspected.push_back(
          {{"point", Json(centre)},
           {"normal", Json(normal)},
           {"foot", Json(mid)},
           {"corners", list},
           {"area_m2", area},
           {"reason", std::to_string(readings.size()) +
                          " readings of the table inside the model, " +
                          std::to_string(foot->readings) + " of them along a line turned " +
                          std::to_string(std::lround(geometry::Degrees(turn))) +
                          " deg from the part's face: a face the model misses meets the table "
                          "there"}});
    }
    if (!suspected.empty()) (*view)["suspected_faces"] = suspected;
  }

  // The faces the integration asks to measure, in its order, that no view covered: a view
  // covers a face it met within the incidence limit with the face's centre inside its grid; a
  // view that could not be taken covers the face it was for (its normal within 10 deg, its
  // centre within 10 mm).
  static std::vector<FaceToView> Pending(const State& state, EntityId object) {
    std::vector<FaceToView> out;
    const Descriptor* v = state.Current(object, "object.verification");
    nlohmann::json j =
        v != nullptr ? nlohmann::json::parse(std::get<JsonText>(v->value).text, nullptr, false)
                     : nlohmann::json();
    if (!j.is_object() || !j.contains("faces") || !j["faces"].is_array())
      j = BoxFaces(state, object);
    if (!j.is_object() || !j.contains("faces") || !j["faces"].is_array()) return out;
    const nlohmann::json views = Views(state, object);
    const FaceViewOptions options;
    // First the faces the views suspected (Suspect): looks of their own at the wrist's limit,
    // along the face and then turned (AimedLooks), as a part of a face gets.
    for (const nlohmann::json& w : views) {
      if (!w.is_object() || !w.contains("suspected_faces")) continue;
      for (const nlohmann::json& f : w["suspected_faces"]) {
        std::optional<FaceToView> face = FaceFromJson(f);
        if (!face) continue;
        face->part = true;
        if (AimedLooks(*face, views) < 3) out.push_back(std::move(*face));
      }
    }
    for (const nlohmann::json& f : j["faces"]) {
      std::optional<FaceToView> face = FaceFromJson(f);
      if (!face) continue;
      // A face no sensor measured, or a part of one that no measurement came near, that a
      // view covered, and that is still there, gets a look of its own (a view aimed at it
      // alone, with a finer grid: a small face a wide view passed over).
      // So does a face measured once that a wide view covered and left unsettled, where a
      // beam within the limits meets it (random-convex-1033 o1's small top: one wide look
      // passed over it, 3.9 deg off; an undercut no such beam meets would waste a view).
      const Coverage covered = CoveredBy(*face, views);
      if (covered == Coverage::kNone ||
          (covered == Coverage::kWide &&
           (face->surface == 0 || face->part || !CandidateBeams(*face, options).empty())) ||
          (covered == Coverage::kAimed && (face->surface == 0 || face->part) &&
           AimedLooks(*face, views) < (face->across != 0 ? 1 : 3)))
        out.push_back(std::move(*face));
    }
    return out;
  }

  // A listed face (its point, outward normal, corners, area, surface and whether it is a part);
  // nullopt without corners or a normal.
  static std::optional<FaceToView> FaceFromJson(const nlohmann::json& f) {
    if (!f.is_object() || !f.contains("corners") || !f["corners"].is_array()) return std::nullopt;
    FaceToView face;
    face.point = ToVec(f.value("point", nlohmann::json()));
    face.normal = ToVec(f.value("normal", nlohmann::json()));
    face.area_m2 = f.value("area_m2", 0.0);
    face.surface = f.value("surface", int64_t{0});
    face.part = f.value("part", false);
    face.across = f.value("across", int64_t{0});
    if (face.normal.norm() < 0.5) return std::nullopt;
    face.normal.normalize();
    for (const nlohmann::json& c : f["corners"]) face.corners.push_back(ToVec(c));
    return face;
  }

  enum class Coverage { kNone, kWide, kAimed };
  // How the views covered a face: a view aimed at it (its normal within 10 deg, its centre
  // within 10 mm), taken or not; or one that met it within the incidence limit with its
  // centre inside the grid.
  static Coverage CoveredBy(const FaceToView& face, const nlohmann::json& views) {
    const FaceViewOptions options;
    Coverage out = Coverage::kNone;
    for (const nlohmann::json& w : views) {
      if (!w.is_object() || !w.contains("face") || !w["face"].is_object()) continue;
      if (AimedAt(w, face)) return Coverage::kAimed;
      if (!w.contains("beam")) continue;
      const Vec3 beam = ToVec(w["beam"]);
      if (beam.norm() > 0.5 && Incidence(beam, face.normal) <= options.max_incidence_rad &&
          ViewCovers(beam, ToVec(w["corner"]), ToVec(w["along_row"]), ToVec(w["along_col"]),
                     face.point, 0.003))
        out = Coverage::kWide;
    }
    return out;
  }

  // Whether view `w` (an object with a "face") was aimed at `face` alone: its normal within
  // 10 deg, its centre within 10 mm, focused on it or never taken.
  static bool AimedAt(const nlohmann::json& w, const FaceToView& face) {
    const Vec3 wn = ToVec(w["face"].value("normal", nlohmann::json()));
    const Vec3 wp = ToVec(w["face"].value("point", nlohmann::json()));
    return wn.dot(face.normal) > std::cos(geometry::Radians(10)) &&
           (wp - face.point).norm() < 0.01 && (w.value("focused", false) || !w.contains("beam"));
  }

  // How many looks aimed at a side of the box were taken and found no face there (nothing, or
  // only faces measured elsewhere); 3 (no more looks) once one could not be taken or found one.
  static int AimedLooks(const FaceToView& face, const nlohmann::json& views) {
    int looks = 0;
    for (const nlohmann::json& w : views) {
      if (!w.is_object() || !w.contains("face") || !w["face"].is_object() || !AimedAt(w, face))
        continue;
      const std::string outcome = w.value("outcome", "");
      if (outcome != "nothing" && outcome != "confirmed") return 3;
      ++looks;
    }
    return looks;
  }

  // An object with a box that has a height but no model yet (no plane measured): the box's
  // top and sides (ConvexPolytope::FromBox's faces but the base) are the faces to look at, as
  // the integration would list them.
  static nlohmann::json BoxFaces(const State& state, EntityId object) {
    if (state.Current(object, "object.model") != nullptr) return nullptr;
    const Descriptor* b = state.Current(object, "object.bbox");
    if (b == nullptr) return nullptr;
    const Box3 box = std::get<Box3>(b->value);
    if (box.Size().minCoeff() <= 0) return nullptr;
    nlohmann::json faces = nlohmann::json::array();
    const geometry::ConvexPolytope cube = geometry::ConvexPolytope::FromBox(box);
    for (const geometry::ConvexPolytope::Face& f : cube.faces()) {
      if (f.plane.normal().z() < -0.5 || f.loop.size() < 3) continue;  // the base
      std::vector<Vec3> corners;
      for (int i : f.loop) corners.push_back(cube.vertices()[i]);
      const auto [t1, t2] = geometry::PlaneBasis(f.plane.normal());
      std::vector<geometry::Vec2> outline;
      Vec3 c = Vec3::Zero();
      nlohmann::json list = nlohmann::json::array();
      for (const Vec3& x : corners) {
        outline.emplace_back(x.dot(t1), x.dot(t2));
        c += x / static_cast<double>(corners.size());
        list.push_back(Json(x));
      }
      faces.push_back({{"point", Json(c)},
                       {"normal", Json(f.plane.normal())},
                       {"area_m2", geometry::Polygon2(outline).Area()},
                       {"corners", list}});
    }
    // The top first (the polytope lists it last), then the sides in its order.
    if (!faces.empty()) std::rotate(faces.begin(), faces.end() - 1, faces.end());
    return {{"faces", faces}};
  }

  // The view's patches on the blackboard: the table is no face of the object, nor what lies
  // nearer another object's box than this one's, or farther than 12 mm from it (the box may
  // stop short of a face no sensor measured, so it is no tight limit).
  static void Interpret(const State& state, EntityId object, const Box3& box, double table,
                        const PointGrid& grid, const FaceView& plan,
                        const std::vector<FaceToView>& pending, nlohmann::json* view,
                        ActionBatch* batch) {
    PatchOptions patch_options;
    double worst = 0;
    for (const FaceToView& f : pending) {
      const double inc = Incidence(plan.beam, f.normal);
      if (inc <= FaceViewOptions().max_incidence_rad) worst = std::max(worst, inc);
    }
    patch_options.noise_m = 5e-5 / std::max(0.3, std::cos(worst));
    const PatchSegmentation seg = SegmentPointGrid(grid, patch_options);
    // The measured points of an object's surfaces.
    const auto measured_points = [&](EntityId o) {
      std::vector<Vec3> out;
      for (EntityId e : state.Children(o, EntityKind::kSurface)) {
        if (const Descriptor* p = state.Current(e, "surface.points")) {
          const auto& points = std::get<std::vector<Vec3>>(p->value);
          out.insert(out.end(), points.begin(), points.end());
        }
      }
      return out;
    };
    const auto nearest = [](const std::vector<Vec3>& points, const Vec3& x) {
      double best = std::numeric_limits<double>::infinity();
      for (const Vec3& q : points) best = std::min(best, (q - x).squaredNorm());
      return best;
    };
    // An object's verified faces that bound every point measured on it (98 % of them within
    // 1.5 mm behind the plane): faces of its hull, which nothing of it lies beyond.
    using HullFaces = std::vector<std::pair<EntityId, Plane>>;
    const auto bounding_faces = [&](EntityId o, const std::vector<Vec3>& points) {
      HullFaces out;
      if (points.empty()) return out;
      for (EntityId e : state.Children(o, EntityKind::kSurface)) {
        const Descriptor* d = state.Current(e, "surface.plane");
        if (d == nullptr || d->status != DescriptorStatus::kVerified) continue;
        const Plane& plane = std::get<Plane>(d->value);
        size_t beyond = 0;
        for (const Vec3& x : points) beyond += plane.SignedDistance(x) > 0.0015;
        if (50 * beyond <= points.size()) out.emplace_back(e, plane);
      }
      return out;
    };
    // The face of `faces` that a point lies 5 mm and more beyond, or 0.
    const auto beyond_which = [](const HullFaces& faces, const Vec3& x) -> EntityId {
      for (const auto& [e, plane] : faces) {
        if (plane.SignedDistance(x) > 0.005) return e;
      }
      return 0;
    };
    struct Other {
      Box3 box;
      std::vector<Vec3> points;
      HullFaces bounding;
    };
    std::vector<Other> others;
    for (EntityId o : state.EntitiesOfKind(EntityKind::kObject)) {
      const Descriptor* b = o == object ? nullptr : state.Current(o, "object.bbox");
      if (b == nullptr) continue;
      std::vector<Vec3> points = measured_points(o);
      HullFaces bounding = bounding_faces(o, points);
      others.push_back({std::get<Box3>(b->value), std::move(points), std::move(bounding)});
    }
    const std::vector<Vec3> own_points = measured_points(object);
    const HullFaces own_bounding = bounding_faces(object, own_points);
    // Where the boxes overlap (those of objects turned in plan do), a point is the object's
    // whose measured points lie nearest it.
    const auto ours = [&](const Vec3& x) {
      const double d = BoxDistance(box, x);
      if (d > 0.012 || x.z() < table + 0.0008) return false;
      for (const Other& other : others) {
        const double od = BoxDistance(other.box, x);
        if (od < d) return false;
        if (od == d && !other.points.empty() && !own_points.empty() &&
            nearest(other.points, x) < nearest(own_points, x))
          return false;
      }
      return true;
    };
    struct Known {
      EntityId surface;
      Plane plane;
      std::vector<Vec3> points;
    };
    std::vector<Known> known;
    for (EntityId e : state.Children(object, EntityKind::kSurface)) {
      const Descriptor* d = state.Current(e, "surface.plane");
      if (d == nullptr) continue;
      Known k{e, std::get<Plane>(d->value), {}};
      if (const Descriptor* p = state.Current(e, "surface.points"))
        k.points = std::get<std::vector<Vec3>>(p->value);
      known.push_back(std::move(k));
    }
    int next = static_cast<int>(state.Children(object, EntityKind::kSurface).size());
    const Descriptor* category = state.Current(object, "object.category");
    const bool convex = category != nullptr && std::get<std::string>(category->value) == "convex";
    const bool concave = category != nullptr && std::get<std::string>(category->value) == "concave";
    nlohmann::json found = nlohmann::json::array(), confirmed = nlohmann::json::array(),
                   rejected = nlohmann::json::array();
    std::vector<EntityId> taken;
    for (const PlanarPatch& patch : seg.patches) {
      if (IsTablePatch(patch, table, 0.0015, 0.99)) {
        rejected.push_back({{"points", patch.points.size()}, {"why", "the table"}});
        continue;
      }
      std::vector<Vec3> on;
      for (const Vec3& x : patch.points) {
        if (ours(x)) on.push_back(x);
      }
      if (on.size() < kMinPoints || on.size() * 10 < patch.points.size() * 7) {
        rejected.push_back({{"points", patch.points.size()},
                            {"on_object", on.size()},
                            {"why", "not on the object (another's, or beyond its box)"}});
        continue;
      }
      Result<PlaneFit> fit = FitPlane(on);
      if (!fit.ok()) continue;
      const Plane measured =
          fit->plane.normal().dot(grid.toward_sensor) >= 0 ? fit->plane : fit->plane.Flipped();
      const double baseline = std::max(0.004, 3.5 * fit->spread_m);
      // The mount's calibrated tilt (about 0.5 deg) shears what a beam at a steep incidence
      // reads: the plane's normal is known no better than that share of it.
      const double sigma_n = kMountTiltRad * std::sin(Incidence(plan.beam, measured.normal()));
      // A surface already known there: the same plane, or its own points on this one.
      EntityId same = 0;
      for (const Known& k : known) {
        if (std::find(taken.begin(), taken.end(), k.surface) != taken.end()) continue;
        double off = 0;
        for (const Vec3& x : on) off += std::abs(k.plane.SignedDistance(x));
        off /= static_cast<double>(on.size());
        int agree = 0;
        for (const Vec3& x : k.points) agree += std::abs(measured.SignedDistance(x)) < 0.001;
        const bool points_on = k.points.size() >= 3 &&
                               agree * 10 >= static_cast<int>(k.points.size()) * 8 &&
                               k.plane.AngleTo(measured) < geometry::Radians(30);
        if ((k.plane.AngleTo(measured) < geometry::Radians(4) && off < 0.0015) || points_on) {
          same = k.surface;
          break;
        }
      }
      if (same != 0) {
        taken.push_back(same);
        const Descriptor* old = state.Current(same, "surface.plane");
        const Plane& was = std::get<Plane>(old->value);
        double off = 0;
        for (const Vec3& x : on) off += std::abs(was.SignedDistance(x));
        off /= static_cast<double>(on.size());
        // A plane within what the view itself can tell is verified, and known as well as the
        // two measurements together tell: their inverse-variance weighted mean (the offsets
        // compared at the patch's middle; a view at a steep incidence weighs less, its normal
        // known no better than the mount's tilt there), its sigmas no smaller than the
        // calibration's share (or the earlier measurement's, where that was squarer). Kept as
        // it stood, with the sigmas of one small patch, two corners the views saw 10 mm apart
        // could not be told apart (build/bin/generality --noise-seeds 3: convex 79 -> 80 %
        // exact, the normal error's median 0.25 -> 0.13 deg). One farther off is replaced.
        if (was.AngleTo(measured) < std::max(geometry::Radians(1.0), 2 * sigma_n) && off < 0.0008) {
          const PostOptions view_sigmas = PlaneOptions(baseline);
          const std::vector<double>& c = old->uncertainty.covariance;
          const double vn_old = c.size() == 4 && c[0] > 0 ? c[0] : 1e-4;
          const double vd_old = c.size() == 4 && c[3] > 0 ? c[3] : 1e-6;
          const double vn_view = std::max(view_sigmas.uncertainty.covariance[0], sigma_n * sigma_n);
          // The mount's tilt moves what the beam reads, some 100 mm from the window, sideways
          // as well: the offset is known no better than that share of it either.
          const double vd_view =
              view_sigmas.uncertainty.covariance[3] + std::pow(kReadDistanceM * sigma_n, 2);
          const Vec3 n = (was.normal() / vn_old + measured.normal() / vn_view).normalized();
          Vec3 middle = Vec3::Zero();
          for (const Vec3& x : on) middle += x / static_cast<double>(on.size());
          const double shift =
              (was.SignedDistance(middle) / vd_old + measured.SignedDistance(middle) / vd_view) /
              (1 / vd_old + 1 / vd_view);
          PostOptions p = PostOptions::WithStatus(DescriptorStatus::kVerified);
          p.uncertainty.covariance = {
              std::max(1 / (1 / vn_old + 1 / vn_view),
                       std::min(vn_old, std::max(4e-6, sigma_n * sigma_n))),
              0, 0, std::max(1 / (1 / vd_old + 1 / vd_view), std::min(vd_old, 0.0002 * 0.0002))};
          p.supersedes = old->id;
          batch->PostDescriptor(same, "surface.plane", *Plane::Create(n, n.dot(middle - shift * n)),
                                p);
          // Where the view saw it joins where it was measured (what the integration asks of
          // the parts of a face that nothing came near).
          PostPoints(state, same, measured, on, batch);
        } else {
          PostOptions p = PlaneOptions(baseline, DescriptorStatus::kVerified);
          p.uncertainty.covariance[0] = std::max(p.uncertainty.covariance[0], sigma_n * sigma_n);
          p.supersedes = old->id;
          batch->PostDescriptor(same, "surface.plane", measured, p);
          PostPoints(state, same, measured, on, batch);
        }
        confirmed.push_back(same);
        continue;
      }
      // A patch beyond a face of the object's hull (80 % of its points 5 mm and more), in a
      // neighbour's box and beyond no face of the neighbour's hull, is the neighbour's: a face
      // of it not yet measured, that no measured point of the neighbour's lies nearer
      // (random-concave-1025's T took in the step's bar top, 24 mm beyond the T's verified
      // back, in the step's box, while the step had measured its post's top only). Beyond both
      // objects' hulls, it is the object's, as the box says (the step's own bar).
      {
        size_t beyond = 0;
        EntityId past = 0;
        for (const Vec3& x : on) {
          const EntityId e = beyond_which(own_bounding, x);
          if (e == 0) continue;
          const bool theirs = std::any_of(others.begin(), others.end(), [&](const Other& o) {
            return BoxDistance(o.box, x) == 0 && beyond_which(o.bounding, x) == 0;
          });
          if (theirs) ++beyond, past = e;
        }
        if (beyond * 10 >= on.size() * 8) {
          rejected.push_back({{"points", patch.points.size()},
                              {"beyond", beyond},
                              {"surface", past},
                              {"why", "beyond a face that bounds the object, in another's box"}});
          continue;
        }
      }
      // A face of a convex object bounds every point measured on it: a plane with the
      // object's points well outside it (3 mm and more) is another's face, seen past the
      // object's edge within its box's margin; unless the patch, parallel to a known face
      // (within 10 deg), lies inside the object's model (80 % of it within every known plane
      // and the box, to 1.5 mm): a face the model does not have yet, which makes the object
      // concave (an inner corner, a notch's wall, beside the face it parallels). Measured: any
      // patch inside the model, parallel or not, took in more of a neighbour's faces where the
      // box reached over it (build/bin/generality --kind convex: 16 -> 18 over 3 deg).
      const auto inside_the_model = [&] {
        bool parallel = false;
        for (const Known& k : known)
          parallel =
              parallel || k.plane.normal().dot(measured.normal()) > std::cos(geometry::Radians(10));
        if (!parallel) return false;
        int inside = 0;
        for (const Vec3& x : on) {
          bool in = BoxDistance(box, x) < 0.0015;
          for (const Known& k : known) in = in && k.plane.SignedDistance(x) < 0.0015;
          inside += in;
        }
        return inside * 10 >= static_cast<int>(on.size()) * 8;
      };
      if (convex && !inside_the_model()) {
        int outside = 0;
        for (const Known& k : known) {
          for (const Vec3& x : k.points) outside += measured.SignedDistance(x) > 0.003;
        }
        if (outside >= 3) {
          rejected.push_back(
              {{"points", patch.points.size()},
               {"outside", outside},
               {"why", "the object's measured points lie outside it: another's face"}});
          continue;
        }
      }
      // A look at a part of a concave object's face that nothing measured (a cell the
      // evidence filled: the end of a T's bar carried over its stem's side) finds the face that
      // hides there set back from it, facing as it does; one facing otherwise is what the look
      // met past the object's arm or tower (a close neighbour's face, a patch across an edge),
      // not a face of the object (random-concave-1044: a notch's face 34 deg off the U's own).
      // Only of an object called concave: of one not yet called either, an undercut a part's
      // look finds faces otherwise (held-out convex objects 90 -> 86 % exact with it so). So
      // does a look for the face across from a surface with material in front of it (the
      // integration's): it is that material's bound, facing back at the surface.
      if (concave && !pending.empty() && (pending.front().part || pending.front().across != 0) &&
          measured.normal().dot(pending.front().normal) < std::cos(geometry::Radians(10))) {
        rejected.push_back({{"points", patch.points.size()},
                            {"why", "not facing as the part looked at: past the object"}});
        continue;
      }
      // A new face: verified when it faces as a listed face did (the face was there), or when
      // the view measured it squarely and densely enough to stand alone (within 50 deg of its
      // normal, 100 readings or more, their residuals within twice the noise).
      bool as_expected = Incidence(plan.beam, measured.normal()) <= geometry::Radians(50) &&
                         on.size() >= 100 && fit->rms_m <= 2 * patch_options.noise_m;
      for (const FaceToView& f : pending)
        as_expected =
            as_expected || measured.normal().dot(f.normal) > std::cos(geometry::Radians(30));
      EntityRef s = batch->NewEntity(EntityKind::kSurface, object, "s" + std::to_string(++next));
      PostOptions p = PlaneOptions(
          baseline, as_expected ? DescriptorStatus::kVerified : DescriptorStatus::kHypothesized);
      p.uncertainty.covariance[0] = std::max(p.uncertainty.covariance[0], sigma_n * sigma_n);
      batch->PostDescriptor(s, "surface.plane", measured, p);
      batch->PostDescriptor(s, "surface.points", Subsample(on, 60));
      found.push_back({{"normal", Json(measured.normal())},
                       {"offset", measured.offset()},
                       {"points", on.size()},
                       {"rms_m", fit->rms_m}});
    }
    // A surface measured once that this view saw squarely enough, where no patch confirmed
    // it: when fewer than 60 % of the object's readings where its face would be (those not
    // well in front of it) lie on its plane (within 1 mm; a face that is there has nearly all
    // of them), the plane was wrong (a patch that reached over an edge); it is rejected, with
    // what the view read. Where the face would be is where the model has it and within 4 mm
    // of where it was measured: beyond its measured points, a model's face can reach over
    // where the object ends (a box side not yet measured), and readings past that end say the
    // face is smaller, not that it is not there.
    nlohmann::json contradicted = nlohmann::json::array();
    for (const FaceToView& f : pending) {
      if (f.surface == 0 || std::find(taken.begin(), taken.end(), f.surface) != taken.end() ||
          Incidence(plan.beam, f.normal) > FaceViewOptions().max_incidence_rad ||
          f.corners.size() < 3)
        continue;
      const Descriptor* d = state.Current(f.surface, "surface.plane");
      if (d == nullptr || d->status != DescriptorStatus::kHypothesized) continue;
      const Plane& plane = std::get<Plane>(d->value);
      const auto [t1, t2] = geometry::PlaneBasis(plane.normal());
      std::vector<Vec2> outline;
      for (const Vec3& c : f.corners) outline.emplace_back(c.dot(t1), c.dot(t2));
      const geometry::Polygon2 polygon(outline);
      std::vector<Vec2> where;
      if (const Descriptor* pts = state.Current(f.surface, "surface.points")) {
        for (const Vec3& x : std::get<std::vector<Vec3>>(pts->value))
          where.emplace_back(x.dot(t1), x.dot(t2));
      }
      where = geometry::ConvexHull(std::move(where));
      int inside = 0, on = 0;
      for (size_t i = 0; i < grid.points.size(); ++i) {
        if (!grid.valid[i] || !ours(grid.points[i])) continue;
        const Vec3& x = grid.points[i];
        // Where the beam through this reading meets the plane.
        const double along = plane.SignedDistance(x) / plane.normal().dot(plan.beam);
        const Vec3 hit = x - along * plan.beam;
        const Vec2 q(hit.dot(t1), hit.dot(t2));
        if (!polygon.Contains(q) || !geometry::NearConvexHull(where, q, 0.004)) continue;
        double edge = 1e9;
        for (size_t k = 0; k < outline.size(); ++k)
          edge = std::min(
              edge, geometry::SegmentDistance(q, outline[k], outline[(k + 1) % outline.size()]));
        if (edge < 0.002) continue;
        // A reading well in front of the face (4 mm and more) is something between it and the
        // sensor (a U's other arm): it says nothing about the face.
        const double off = plane.SignedDistance(x);
        if (off > 0.004) continue;
        ++inside;
        on += std::abs(off) < 0.001;
      }
      if (inside >= static_cast<int>(kMinPoints) && on * 10 < inside * 6) {
        batch->ChangeStatus(d->id, DescriptorStatus::kRejected,
                            "a view of the laser read " + std::to_string(inside) +
                                " points where the face would be, " + std::to_string(on) +
                                " of them on its plane");
        contradicted.push_back({{"surface", f.surface}, {"readings", inside}, {"on_plane", on}});
      }
    }
    (*view)["rejected_surfaces"] = contradicted;
    (*view)["rejected_patches"] = rejected;
    (*view)["new_surfaces"] = found;
    (*view)["confirmed_surfaces"] = confirmed;
    (*view)["outcome"] = !found.empty() ? "measured" : !confirmed.empty() ? "confirmed" : "nothing";
    if (found.empty() && confirmed.empty())
      (*view)["reason"] = "no planar patch of the object in the view (" +
                          std::to_string(seg.patches.size()) + " patches in all)";
  }

  // Whether the arm can put the window at every corner of every layer of the grid and at its
  // middle (the reach is a shell about the shoulder); why not, when not.
  static bool GridReachable(const Laser& laser, const FaceView& plan, std::string* why) {
    for (const Vec3& c : plan.corners) {
      for (const auto& [a, b] : {std::pair{0.0, 0.0}, std::pair{1.0, 0.0}, std::pair{0.0, 1.0},
                                 std::pair{1.0, 1.0}, std::pair{0.5, 0.5}}) {
        const Vec3 at = c + a * plan.along_row + b * plan.along_col;
        if (!laser.arm->Reachable(FlangeFor(laser.mount, at, plan.beam), why)) return false;
      }
    }
    return true;
  }

  // To `target` without passing through the object: up over everything first, across, then
  // down, where the straight way is blocked.
  static Status MoveClear(const Laser& laser, const Box3& box, double table, const Pose& target) {
    Result<drivers::Motion> direct = laser.arm->MoveTo(target, 0);
    if (direct.ok() || direct.status().code() == StatusCode::kAborted) return direct.status();
    const double clear_z = std::max(box.max().z() + 0.1, table + 0.15);
    const Pose now = laser.arm->CurrentPose();
    for (const Pose& via :
         {Pose(now.rotation(), Vec3(now.translation().x(), now.translation().y(),
                                    std::max(now.translation().z(), clear_z))),
          Pose(target.rotation(), Vec3(target.translation().x(), target.translation().y(),
                                       std::max(target.translation().z(), clear_z)))}) {
      Result<drivers::Motion> moved = laser.arm->MoveTo(via, 0);
      if (!moved.ok()) return moved.status();
    }
    return laser.arm->MoveTo(target, 0).status();
  }

  static void Record(const State& state, EntityId object, const nlohmann::json& view,
                     ActionBatch* batch) {
    nlohmann::json all = Views(state, object);
    all.push_back(view);
    const Descriptor* old = state.Current(object, "object.views");
    batch->PostDescriptor(object, "object.views", JsonText{all.dump()},
                          old ? PostOptions::Superseding(old->id) : PostOptions{});
  }

  Spec spec_{"range.view_faces",
             "range",
             {"object.position", "object.bbox", "object.verification"},
             {"surface.plane", "surface.points", "object.views"}};
};

// --- range.segment_image -------------------------------------------------------------------

class SegmentImageSource final : public KnowledgeSource {
 public:
  const Spec& spec() const override { return spec_; }

  // Objects with a box and no surfaces found yet.
  std::vector<EntityId> Targets(const State& state) const override {
    std::vector<EntityId> out;
    for (EntityId o : ObjectsWithout(state, {"object.position", "object.bbox"}, "object.model")) {
      if (state.Children(o, EntityKind::kSurface).empty()) out.push_back(o);
    }
    return out;
  }

  void Run(EntityId object, const State& state, const Devices& devices,
           ActionBatch* batch) override {
    Laser laser;
    Box3 box;
    double table = 0;
    if (!OpenOnObject(state, object, devices, batch, &laser, &box, &table)) return;
    const geometry::Box2 region =
        geometry::Box2(box.min().head<2>(), box.max().head<2>()).Inflated(0.004);
    const std::optional<RangeImage> image =
        ImageDown(laser, region, 0.002, WindowHeight(table, box.max().z()), "range image", batch);
    if (!image) return;
    // Planar patches under the laser's noise (the reference's gradient segmentation,
    // SegmentRangeImage, finds the same faces on clean images; the patches are fitted to their
    // own readings only, never across an edge).
    const PatchSegmentation seg = SegmentPlanarPatches(*image, table);
    int k = static_cast<int>(state.Children(object, EntityKind::kSurface).size());
    int found = 0;
    for (const PlanarPatch& r : seg.patches) {
      if (KnownSurface(state, object, r.points)) continue;
      ++found;
      EntityRef s = batch->NewEntity(EntityKind::kSurface, object, "s" + std::to_string(++k));
      batch->PostDescriptor(s, "surface.points", Subsample(r.points, 40));
    }
    if (found == 0)
      return batch->Fail(FailureKind::kTargetGone,
                         "target vanished: the range image shows no surface above the table");
  }

 private:
  Spec spec_{
      "range.segment_image", "range", {"object.position", "object.bbox"}, {"surface.points"}};
};

// --- range.scan_workspace ------------------------------------------------------------------

class ScanWorkspaceSource final : public KnowledgeSource {
 public:
  const Spec& spec() const override { return spec_; }

  std::vector<EntityId> Targets(const State& state) const override {
    std::vector<EntityId> out;
    for (EntityId w : state.EntitiesOfKind(EntityKind::kWorkspace)) {
      if (state.Current(w, "workspace.bounds") != nullptr &&
          state.Current(w, "workspace.object_count") == nullptr) {
        out.push_back(w);
      }
    }
    return out;
  }

  void Run(EntityId workspace, const State& state, const Devices& devices,
           ActionBatch* batch) override {
    Laser laser;
    if (!OpenLaser(devices, batch, &laser)) return;
    const Descriptor* bounds = state.Current(workspace, "workspace.bounds");
    if (bounds == nullptr)
      return batch->Fail(FailureKind::kTargetGone, "target vanished: the workspace has no bounds");
    const Box3 cell = std::get<Box3>(bounds->value);
    const double table = cell.min().z();
    // A reading every 5 mm over the table, 5 mm in from its edges.
    const geometry::Box2 region =
        geometry::Box2(cell.min().head<2>(), cell.max().head<2>()).Inflated(-0.005);
    const std::optional<RangeImage> image =
        ImageDown(laser, region, 0.005, WindowHeight(table, table), "workspace scan", batch);
    if (!image) return;
    std::vector<FoundEntity> found;
    for (const FoundObject& f : FindObjects(*image, table)) found.push_back({f.position, f.bbox});
    // A 5 mm grid: the centroid to about 1.5 mm, the height to the laser's accuracy.
    PostFoundObjects(workspace, found, {2.5e-6, 0, 0, 0, 2.5e-6, 0, 0, 0, 1e-7}, 0.8, batch);
  }

 private:
  Spec spec_{
      "range.scan_workspace",
      "range",
      {},
      {"workspace.object_count", "workspace.relative_positions", "object.position", "object.bbox"}};
};

}  // namespace

void AddRangeSources(KnowledgeSourceList* list) {
  list->push_back(std::make_unique<CentroidHeightSource>());
  list->push_back(std::make_unique<ScanWorkspaceSource>());
  list->push_back(std::make_unique<SegmentImageSource>());
  list->push_back(std::make_unique<SideSurfacesSource>());
  list->push_back(std::make_unique<SurfaceCountSource>());
  list->push_back(std::make_unique<SurfaceNormalSource>());
  list->push_back(std::make_unique<SurfaceTypeSource>());
  list->push_back(std::make_unique<ViewFacesSource>());
  list->push_back(std::make_unique<VerifySurfaceSource>());
  list->push_back(std::make_unique<VerifyAdjacentSource>());
}

}  // namespace aex::knowledge_sources::range
