// SimCell: the simulated workcell (drivers/sim) as an exploration::Cell, with its ground truth
// as an exploration::Truth for the report. The only place that puts the simulator behind the
// engine. Not thread-safe, as the simulated devices are not.
#pragma once

#include <memory>
#include <string>

#include "drivers/sim/workcell.h"
#include "exploration/cell.h"
#include "exploration/truth.h"

namespace aex::daemon {

class SimCell : public exploration::Cell {
 public:
  // Loads the scene file (checked against rules/sensor_profiles.json) and builds the cell.
  // Errors name the file and what is wrong with it.
  static Result<std::unique_ptr<SimCell>> Open(const std::string& scene_path,
                                               const std::string& profiles_path);
  ~SimCell() override;

  std::string name() const override { return workcell_->scene.name; }
  geometry::Box3 workspace() const override { return workcell_->scene.workspace; }
  knowledge_sources::Devices devices() override;
  drivers::Health SensorHealth(const std::string& sensor) const override {
    return workcell_->SensorHealth(sensor);
  }
  const exploration::Truth* truth() const override { return truth_.get(); }

  drivers::sim::Workcell& workcell() { return *workcell_; }

 private:
  SimCell() = default;
  std::unique_ptr<drivers::sim::Workcell> workcell_;
  std::unique_ptr<exploration::Truth> truth_;
};

}  // namespace aex::daemon
