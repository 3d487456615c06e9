#include "knowledge_sources/range/surface_count.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <map>
#include <optional>

#include "geometry/angles.h"

namespace aex::knowledge_sources::range {

using geometry::Vec2;
using geometry::Vec3;

LineCount CountLineSurfaces(const std::vector<Vec2>& heights, const std::vector<Vec3>& points,
                            double spacing_m, double table_z, const SurfaceCountOptions& options) {
  struct Piece {
    bool table = false;
    double z_first = 0, z_last = 0;
    int first = 0, last = 0;
    ProfileSurface surface;
  };
  std::vector<Piece> pieces;
  // Runs of readings without a wide gap, each fitted on its own.
  size_t start = 0;
  for (size_t i = 1; i <= heights.size(); ++i) {
    // A gap splits only where the height also jumps: readings missing on a smooth surface
    // (dropouts at facet edges) are not a new surface.
    const bool split = i == heights.size() ||
                       (heights[i].x() - heights[i - 1].x() > options.gap_samples * spacing_m &&
                        std::abs(heights[i].y() - heights[i - 1].y()) > options.step_m);
    if (!split) continue;
    const std::vector<Vec2> run(heights.begin() + static_cast<long>(start),
                                heights.begin() + static_cast<long>(i));
    for (ProfileSurface s : FitProfile(run, options.fit)) {
      s.first += static_cast<int>(start);
      s.last += static_cast<int>(start);
      Piece p;
      p.first = s.first;
      p.last = s.last;
      p.z_first = heights[s.first].y();
      p.z_last = heights[s.last].y();
      double mean = 0;
      for (int k = s.first; k <= s.last; ++k) mean += heights[k].y();
      mean /= (s.last - s.first + 1);
      p.table = std::abs(mean - table_z) < options.table_band_m && s.type == "planar" &&
                std::abs(std::sin(s.angle_rad)) < 0.05;
      p.surface = s;
      pieces.push_back(p);
    }
    start = i;
  }
  LineCount out;
  for (size_t k = 0; k < pieces.size(); ++k) {
    if (!pieces[k].table) {
      ++out.surfaces;
      ScanPiece sp;
      sp.surface = pieces[k].surface;
      sp.points.assign(points.begin() + pieces[k].first, points.begin() + pieces[k].last + 1);
      out.pieces.push_back(std::move(sp));
    }
    if (k > 0 && std::abs(pieces[k].z_first - pieces[k - 1].z_last) > options.step_m) {
      ++out.surfaces;
      ++out.steps;
    }
  }
  return out;
}

int ModeOfCounts(const std::vector<int>& counts) {
  std::map<int, int> histogram;
  for (int c : counts) {
    if (c > 0) ++histogram[c];
  }
  int best = 0, times = 0;
  for (const auto& [count, n] : histogram) {  // ascending: a tie keeps the smaller
    if (n > times) {
      best = count;
      times = n;
    }
  }
  return best;
}

double EstimateSurfaceCount(const std::vector<int>& along_x, const std::vector<int>& along_y) {
  const int x = ModeOfCounts(along_x), y = ModeOfCounts(along_y);
  if (x == 0) return y;
  if (y == 0) return x;
  return 0.5 * (x + y);
}

Result<PlaneFit> FitPlane(const std::vector<Vec3>& points) {
  if (points.size() < 3) return InvalidArgument("a plane fit needs three or more points");
  Vec3 mean = Vec3::Zero();
  for (const Vec3& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const Vec3& p : points) scatter += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);  // ascending eigenvalues
  Vec3 n = eig.eigenvectors().col(0);
  if (n.z() < 0) n = -n;  // looking down: the normal toward the sensor
  Result<geometry::Plane> plane = geometry::Plane::FromPointNormal(mean, n);
  if (!plane.ok()) return plane.status();
  PlaneFit fit;
  fit.plane = *plane;
  double sum = 0;
  for (const Vec3& p : points) {
    const double d = std::abs(plane->SignedDistance(p));
    sum += d * d;
    fit.worst_m = std::max(fit.worst_m, d);
  }
  fit.rms_m = std::sqrt(sum / static_cast<double>(points.size()));
  fit.spread_m =
      std::sqrt(std::max(0.0, eig.eigenvalues()(1)) / static_cast<double>(points.size()));
  return fit;
}

namespace {

// The steepest face the beam looking down measures: the laser's incidence limit, 70 deg, and
// 2 deg for the noise of a plane fitted across two lines.
const double kSteepestSeenCos = std::cos(geometry::Radians(72));

PieceGroup OfPiece(const ScanPiece& piece) {
  PieceGroup g{piece.points, 1, {}};
  if (piece.line >= 0) g.by_line.emplace_back(piece.line, piece.points);
  return g;
}

// Whether the pieces of `b` may join those of `a` as far as their scan lines go: every line
// both hold continues straight on in the other (within 0.3 mm of one line).
bool LinesAgree(const PieceGroup& a, const PieceGroup& b) {
  for (const auto& [line, points] : b.by_line) {
    for (const auto& [other, theirs] : a.by_line) {
      if (other != line) continue;
      std::vector<Vec3> joined = theirs;
      joined.insert(joined.end(), points.begin(), points.end());
      Result<PlaneFit> fit = FitPlane(joined);
      if (!fit.ok() || fit->spread_m >= 0.0003) return false;
    }
  }
  return true;
}

// The rms of one plane through the points of both, when it fits them within the limits, they
// spread across it (collinear points fit any plane through their line) and the beam looking
// down could have measured it (two straight pieces of two lines, parallel or crossing, always
// fit a plane: a piece of the top and one of a groove's floor beside it fit one as steep as a
// wall, which no reading of the scans lies on); none otherwise.
std::optional<double> JoinedRms(const PieceGroup& a, const PieceGroup& b, double rms_limit_m,
                                double worst_limit_m) {
  if (!LinesAgree(a, b)) return std::nullopt;
  std::vector<Vec3> joined = a.points;
  joined.insert(joined.end(), b.points.begin(), b.points.end());
  Result<PlaneFit> fit = FitPlane(joined);
  if (!fit.ok() || fit->spread_m < 0.0015 || fit->rms_m > rms_limit_m ||
      fit->worst_m > worst_limit_m || fit->plane.normal().z() < kSteepestSeenCos) {
    return std::nullopt;
  }
  return fit->rms_m;
}

// Where a group's points lie in plan, in cells of 7 mm (the scan lines are 6.35 mm apart), for
// telling whether another's touch them.
class Footprint {
 public:
  explicit Footprint(const std::vector<Vec3>& points) { Add(points); }

  void Add(const std::vector<Vec3>& points) {
    for (const Vec3& q : points) cells_[CellOf(q)].push_back(q.head<2>());
  }
  void Add(const Footprint& other) {
    for (const auto& [cell, flat] : other.cells_) {
      std::vector<Vec2>& mine = cells_[cell];
      mine.insert(mine.end(), flat.begin(), flat.end());
    }
  }
  // Whether one of `points` lies within 7 mm of one of the group's, in plan.
  bool Touches(const std::vector<Vec3>& points) const {
    for (const Vec3& q : points) {
      const auto [cx, cy] = CellOf(q);
      for (int dx = -1; dx <= 1; ++dx) {
        for (int dy = -1; dy <= 1; ++dy) {
          const auto it = cells_.find({cx + dx, cy + dy});
          if (it == cells_.end()) continue;
          for (const Vec2& f : it->second) {
            if ((f - q.head<2>()).norm() <= kLink) return true;
          }
        }
      }
    }
    return false;
  }

 private:
  static constexpr double kLink = 0.007;
  static std::pair<int, int> CellOf(const Vec3& q) {
    return {static_cast<int>(std::floor(q.x() / kLink)),
            static_cast<int>(std::floor(q.y() / kLink))};
  }
  std::map<std::pair<int, int>, std::vector<Vec2>> cells_;
};

// Whether `b` continues `a` on the table: its points touch a's in plan, or it lies on one of
// a's lines (LinesAgree then says it goes straight on, across a dropout). Two pieces apart fit
// a plane as well as two pieces of one face do; a face's lines lie side by side.
bool Continues(const PieceGroup& a, const Footprint& where, const PieceGroup& b) {
  for (const auto& [line, points] : b.by_line) {
    for (const auto& [other, theirs] : a.by_line) {
      if (other == line) return true;
    }
  }
  return where.Touches(b.points);
}

void Absorb(PieceGroup* into, const PieceGroup& g) {
  into->points.insert(into->points.end(), g.points.begin(), g.points.end());
  into->pieces += g.pieces;
  for (const auto& [line, points] : g.by_line) {
    auto same = std::find_if(into->by_line.begin(), into->by_line.end(),
                             [&](const auto& l) { return l.first == line; });
    if (same == into->by_line.end()) {
      into->by_line.emplace_back(line, points);
    } else {
      same->second.insert(same->second.end(), points.begin(), points.end());
    }
  }
}

}  // namespace

std::vector<PieceGroup> GroupPieces(const std::vector<ScanPiece>& pieces, double rms_limit_m,
                                    double worst_limit_m) {
  std::vector<PieceGroup> groups;
  std::vector<Footprint> where;  // per group
  for (const ScanPiece& piece : pieces) {
    if (piece.surface.type != "planar" || piece.points.size() < 3) continue;
    const PieceGroup one = OfPiece(piece);
    int best = -1;
    double best_rms = rms_limit_m;
    for (size_t g = 0; g < groups.size(); ++g) {
      if (!Continues(groups[g], where[g], one)) continue;
      const std::optional<double> rms = JoinedRms(groups[g], one, rms_limit_m, worst_limit_m);
      if (rms && *rms <= best_rms) best = static_cast<int>(g), best_rms = *rms;
    }
    if (best < 0) {
      groups.push_back(one);
      where.emplace_back(one.points);
    } else {
      Absorb(&groups[best], one);
      where[best].Add(one.points);
    }
  }
  // Groups that one plane fits once they have grown (a face whose first pieces, of one line,
  // could not tell its plane and started two groups) become one, where they touch.
  for (bool merged = true; merged;) {
    merged = false;
    for (size_t i = 0; i < groups.size() && !merged; ++i) {
      for (size_t j = i + 1; j < groups.size() && !merged; ++j) {
        if (Continues(groups[i], where[i], groups[j]) &&
            JoinedRms(groups[i], groups[j], rms_limit_m, worst_limit_m)) {
          Absorb(&groups[i], groups[j]);
          where[i].Add(where[j]);
          groups.erase(groups.begin() + static_cast<std::ptrdiff_t>(j));
          where.erase(where.begin() + static_cast<std::ptrdiff_t>(j));
          merged = true;
        }
      }
    }
  }
  return groups;
}

}  // namespace aex::knowledge_sources::range
