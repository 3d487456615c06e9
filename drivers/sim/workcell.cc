#include "drivers/sim/workcell.h"

namespace aex::drivers::sim {

Result<std::unique_ptr<Workcell>> Workcell::Open(const Scene& scene,
                                                 const std::string& profiles_path) {
  auto cell = std::make_unique<Workcell>();
  cell->scene = scene;
  Result<World> world = World::Create(cell->scene);
  if (!world.ok()) return world.status();
  cell->world = std::make_unique<World>(std::move(*world));
  Result<Profiles> profiles = Profiles::Load(profiles_path, cell->scene);
  if (!profiles.ok()) return profiles.status();
  cell->profiles = *profiles;
  cell->arm = std::make_unique<SimArm>(cell->world.get(), cell->profiles);
  cell->camera = std::make_unique<SimCamera>(cell->world.get(), cell->profiles, nullptr);
  cell->laser = std::make_unique<SimRange>(cell->world.get(), cell->arm.get(), cell->profiles);
  cell->pad = std::make_unique<SimTactilePad>(cell->world.get(), cell->arm.get(), cell->profiles);
  cell->wrist =
      std::make_unique<SimForceTorque>(cell->world.get(), cell->arm.get(), cell->profiles);
  return cell;
}

Health Workcell::SensorHealth(const std::string& sensor) const {
  if (sensor == "vision") return camera->health();
  if (sensor == "range") return laser->health();
  if (sensor == "tactile") return pad->health();
  return wrist->health();
}

}  // namespace aex::drivers::sim
