// How long the simulated workcell takes to answer: a camera frame of scene 6, a 1,000-point
// line scan, a 100 x 100 range grid and a tactile press. The simulator must never be what
// makes an exploration slow (aim: a camera frame under 20 ms). Prints the times next to the
// robot time each one stands for.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <memory>

#include "drivers/sim/arm.h"
#include "drivers/sim/camera.h"
#include "drivers/sim/range.h"
#include "drivers/sim/touch.h"
#include "recording_reporter.h"

namespace {

using namespace aex::drivers;
using namespace aex::drivers::sim;

struct Cell {
  Cell() {
    const std::string rules = std::string(AEX_SOURCE_DIR) + "/rules/sensor_profiles.json";
    keys = *LoadProfileKeys(rules);
    scene = *LoadSceneFile(std::string(AEX_SOURCE_DIR) + "/scenes/experiment-6.json", keys);
    world = std::make_unique<World>(*World::Create(scene));
    profiles = *Profiles::Load(rules, scene);
    arm = std::make_unique<SimArm>(world.get(), profiles);
  }
  Pose Above(double x, double y, double z, const char* sensor) const {
    const Pose down = Pose::FromRpy(Vec3::Zero(), M_PI, 0, 0);
    return Pose(down.rotation(), Vec3(x, y, z) - down.Rotate(arm->TrueMount(sensor).translation()));
  }
  ProfileKeys keys;
  Scene scene;
  std::unique_ptr<World> world;
  Profiles profiles;
  std::unique_ptr<SimArm> arm;
};

void BM_CameraFrame(benchmark::State& state) {
  Cell c;
  SimCamera camera(c.world.get(), c.profiles, nullptr);
  for (auto _ : state) benchmark::DoNotOptimize(camera.Capture()->image.pixels.data());
}

void BM_LineScan1000(benchmark::State& state) {
  Cell c;
  SimRange laser(c.world.get(), c.arm.get(), c.profiles);
  const Pose a = c.Above(0.02, 0.075, 0.12, "range"), b = c.Above(0.28, 0.075, 0.12, "range");
  for (auto _ : state) benchmark::DoNotOptimize(laser.Line(a, b, 1000)->data());
}

void BM_RangeGrid100(benchmark::State& state) {
  Cell c;
  SimRange laser(c.world.get(), c.arm.get(), c.profiles);
  const Pose corner = c.Above(0.0, 0.305, 0.12, "range");
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        laser.Grid(corner, Vec3(0.305, 0, 0), Vec3(0, -0.305, 0), 100, 100)->data());
  }
}

void BM_TactilePress(benchmark::State& state) {
  Cell c;
  SimTactilePad pad(c.world.get(), c.arm.get(), c.profiles);
  const Pose at = c.Above(0.07, 0.075, 0.032, "tactile");
  for (auto _ : state) benchmark::DoNotOptimize(pad.Press(at, 10.0)->pressure.data());
}

BENCHMARK(BM_CameraFrame)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LineScan1000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RangeGrid100)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TactilePress)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  return aex::bench::RunAndSummarize(argc, argv, [](const aex::bench::RecordingReporter& r) {
    std::printf("\ncamera frame %.2f ms (aim < 20 ms; the camera takes 100 ms of robot time)\n",
                r.Time("BM_CameraFrame"));
    std::printf("1,000-point line scan %.2f ms (20 s of robot time)\n", r.Time("BM_LineScan1000"));
    std::printf("100 x 100 range grid %.2f ms (200 s of robot time)\n", r.Time("BM_RangeGrid100"));
    std::printf("tactile press %.3f ms (1.5 s of robot time)\n", r.Time("BM_TactilePress"));
  });
}
