// Cell: what the exploration engine needs of a workcell — its devices behind the driver
// interfaces, their health, its name and the workspace bounds the operator gives — and,
// only for a simulated cell, the ground truth that a report compares with. Nothing here
// knows of the simulator: drivers/sim is one implementation (through daemon/sim_cell.h), a
// real cell another.
//
// Used from the exploration thread only, as the devices are.
#pragma once

#include <string>

#include "drivers/devices.h"
#include "geometry/box.h"
#include "knowledge_sources/knowledge_source.h"

namespace aex::exploration {

class Truth;

class Cell {
 public:
  virtual ~Cell() = default;
  // The name sessions of this cell are recorded under ("experiment-6").
  virtual std::string name() const = 0;
  // The working volume the operator gives before exploring (workspace.bounds).
  virtual geometry::Box3 workspace() const = 0;
  // The devices; a sensor the cell does not have is nullptr.
  virtual knowledge_sources::Devices devices() = 0;
  // The health the sensor of that name reports ("vision", "range", "tactile", "force").
  virtual drivers::Health SensorHealth(const std::string& sensor) const = 0;
  // The ground truth, when the cell knows it (the simulator); nullptr otherwise. It lives as
  // long as the cell.
  virtual const Truth* truth() const { return nullptr; }
};

}  // namespace aex::exploration
