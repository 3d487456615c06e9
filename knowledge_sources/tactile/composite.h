// The composite tactile imprint of reference section 4.3.1: imprints of the 10 x 16 pad,
// pressed flat on the table plane at overlapping places, put together on one grid in the
// table plane.
//
//  - Directions to explore next (the reference's eight, 0 = north (+y of the pad), counting
//    counter-clockwise): where the contact reaches the pad's first or last row or column, the
//    object goes on that way; a diagonal where it reaches two adjacent extremes.
//  - Registration by least-squared cross-correlation (eqs. 4.8, 4.9): the new imprint slid over
//    the composite a cell at a time within a few cells of where the arm says it is; the squared
//    error of each overlapping row divided by its overlapping taxels, summed over the rows and
//    divided by the overlap's rows x columns; the least error wins, though a shift must halve
//    the error of none (the arm's repeatability is a fraction of a taxel), and an overlap with no
//    object taxel in it is no evidence.
//
// Pure functions and a value type; thread-compatible.
#pragma once

#include <cstdint>
#include <vector>

#include "drivers/devices.h"
#include "geometry/box.h"
#include "geometry/pose.h"

namespace aex::knowledge_sources::tactile {

// A flat press on a thin object squeezes every taxel on it alike, and how far depends on how
// many share the force: readings are taken relative to the imprint's largest, and a taxel is in
// contact above half of it. An imprint whose largest reading is below kNoise touched nothing.
inline constexpr float kContact = 0.5f, kNoise = 0.08f;
// The imprint with its readings divided by the largest (all 0 when that is below kNoise).
drivers::TactileImprint Normalized(drivers::TactileImprint imprint);

// The eight directions (section 4.3.1), unit vectors in the pad frame's x, y.
geometry::Vec2 Direction(int d);
// The directions in which the object leaves this imprint, in descending order (the reference
// pushes them on its stack so; the last pushed is explored first).
std::vector<int> NextDirections(const drivers::TactileImprint& imprint);

class Composite {
 public:
  // A grid over `region` (table plane) at `pitch_m`.
  Composite(const geometry::Box2& region, double pitch_m);

  int rows() const { return rows_; }
  int cols() const { return cols_; }
  double pitch_m() const { return pitch_; }
  geometry::Vec2 origin() const { return origin_; }
  // The value of cell (r, c), 0..1, and whether any imprint covered it.
  float value(int r, int c) const { return value_[r * cols_ + c]; }
  bool seen(int r, int c) const { return seen_[r * cols_ + c] != 0; }
  int presses() const { return presses_; }

  // The shift (cells, along x and y) within +-max_shift at which the imprint best overlaps what
  // the composite holds, by the least-squared error; (0, 0) when nothing overlaps yet.
  std::pair<int, int> BestShift(const drivers::TactileImprint& imprint, int max_shift) const;
  // Adds the imprint, shifted by that many cells; each cell keeps the mean of the readings that
  // landed on it (the largest would grow the contact by a cell wherever two presses' taxels
  // straddle its boundary).
  void Add(const drivers::TactileImprint& imprint, std::pair<int, int> shift);

  // Cell centres in contact (table plane).
  std::vector<geometry::Vec2> ContactCells() const;
  // Those of the largest 8-connected piece of contact: one object is one piece, and a cell or
  // two read in contact apart from it (noise, a press's edge on the table) are not the object.
  std::vector<geometry::Vec2> LargestContact() const;
  // An 8-bit grey image of it (row 0 at the grid's low y), 0 where nothing was seen.
  std::vector<uint8_t> Grey() const;

 private:
  // Where the imprint's taxel (r, c) lands: grid cell (row, col), or false outside.
  bool CellOf(const drivers::TactileImprint& imprint, int r, int c, std::pair<int, int> shift,
              int* row, int* col) const;

  geometry::Vec2 origin_;
  double pitch_;
  int rows_, cols_;
  std::vector<float> value_;  // the mean of the readings that landed on the cell
  std::vector<double> sum_;
  std::vector<int> seen_;  // how many did
  int presses_ = 0;
};

// The contact's outer boundary (the cells' edges around the contact, counter-clockwise, table
// plane) with its staircase smoothed: corners within 0.75 of a cell of the line between their
// neighbours dropped (Douglas-Peucker). Holes are left out. Empty without contact.
std::vector<geometry::Vec2> Boundary(const Composite& composite);

// What the report gives of a thin object's imprint (docs/report-format.md): the outline (the
// contact's Boundary), its area (contact cells), and the length and width: the sides of the
// smallest rectangle around them.
struct ImprintShape {
  std::vector<geometry::Vec2> outline;
  double area_m2 = 0, length_m = 0, width_m = 0;
};
ImprintShape ShapeOf(const Composite& composite);

}  // namespace aex::knowledge_sources::tactile
