#include "daemon/sim_render.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "drivers/sim/arm.h"
#include "drivers/sim/camera.h"
#include "drivers/sim/range.h"
#include "drivers/sim/touch.h"
#include "knowledge_sources/common/png.h"
#include "modeler/render.h"

namespace aex::daemon {

namespace {

using namespace aex::drivers;
using namespace aex::drivers::sim;

Status WritePng(const std::string& path, const std::vector<uint8_t>& grey, int w, int h) {
  const std::vector<uint8_t> png = knowledge_sources::EncodePngGrey(grey, w, h);
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
  if (!out) return IoError(path + ": cannot write the image");
  return Status::Ok();
}

}  // namespace

Result<RenderSummary> RenderScene(const std::string& scene_path, const std::string& out_dir,
                                  const std::string& rules_dir, int grid) {
  const std::string profiles_path = rules_dir + "/sensor_profiles.json";
  Result<ProfileKeys> keys = LoadProfileKeys(profiles_path);
  if (!keys.ok()) return keys.status();
  Result<Scene> scene = LoadSceneFile(scene_path, *keys);
  if (!scene.ok()) return scene.status();
  Result<World> world = World::Create(*scene);
  if (!world.ok()) return world.status();
  Result<Profiles> profiles = Profiles::Load(profiles_path, *scene);
  if (!profiles.ok()) return profiles.status();
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) return IoError(out_dir + ": cannot create the directory: " + ec.message());

  SimArm arm(&*world, *profiles);
  std::ostringstream text;
  text << "scene " << scene->name << ": " << scene->objects.size() << " objects\n";

  SimCamera camera(&*world, *profiles, nullptr);
  Result<CameraFrame> frame = camera.Capture();
  if (frame.ok()) {
    AEX_RETURN_IF_ERROR(WritePng(out_dir + "/camera.png", frame->image.pixels, frame->image.width,
                                 frame->image.height));
    text << "  camera.png: " << frame->image.width << " x " << frame->image.height << "\n";
  } else {
    text << "  camera.png not written: " << frame.status().message() << "\n";
  }

  // The laser 120 mm above the table, tool down, over the whole workspace.
  SimRange laser(&*world, &arm, *profiles);
  const auto& ws = scene->workspace;
  const Pose down = Pose::FromRpy(Vec3::Zero(), M_PI, 0, 0);
  const Vec3 mount = down.Rotate(arm.TrueMount("range").translation());
  const Pose corner(down.rotation(), Vec3(ws.min().x(), ws.max().y(), ws.min().z() + 0.12) - mount);
  Result<std::vector<RangeReading>> readings =
      laser.Grid(corner, Vec3(ws.Size().x(), 0, 0), Vec3(0, -ws.Size().y(), 0), grid, grid);
  if (readings.ok()) {
    std::vector<uint8_t> depth(static_cast<size_t>(grid) * grid, 0);
    int valid = 0;
    for (size_t i = 0; i < readings->size(); ++i) {
      const RangeReading& r = (*readings)[i];
      if (!r.valid) continue;
      ++valid;
      const double height = 0.12 - r.range_m;  // above the table
      depth[i] = static_cast<uint8_t>(std::clamp(40.0 + height / 0.06 * 215.0, 1.0, 255.0));
    }
    AEX_RETURN_IF_ERROR(WritePng(out_dir + "/range.png", depth, grid, grid));
    text << "  range.png: " << grid << " x " << grid << " readings, " << valid << " valid\n";
  } else {
    text << "  range.png not written: " << readings.status().message() << "\n";
  }

  if (!scene->objects.empty()) {
    Result<TruthObject> truth = GroundTruth(scene->objects[0]);
    if (!truth.ok()) return truth.status();
    const geometry::Box3 b = truth->polyhedron.Bounds();
    SimTactilePad pad(&*world, &arm, *profiles);
    const Vec3 offset = down.Rotate(arm.TrueMount("tactile").translation());
    const Pose at(down.rotation(),
                  Vec3(b.Center().x(), b.Center().y(), b.max().z() + 0.002) - offset);
    Result<TactileImprint> imprint = pad.Press(at, 10.0);
    if (imprint.ok()) {
      const int scale = 16;
      std::vector<uint8_t> img(static_cast<size_t>(imprint->rows * scale) * imprint->cols * scale);
      for (int y = 0; y < imprint->rows * scale; ++y) {
        for (int x = 0; x < imprint->cols * scale; ++x) {
          const float p = imprint->pressure[(y / scale) * imprint->cols + x / scale];
          img[static_cast<size_t>(y) * imprint->cols * scale + x] =
              static_cast<uint8_t>(255 - 255 * p);
        }
      }
      AEX_RETURN_IF_ERROR(
          WritePng(out_dir + "/tactile.png", img, imprint->cols * scale, imprint->rows * scale));
      text << "  tactile.png: the pad on " << scene->objects[0].id << " with " << imprint->force_n
           << " N\n";
    } else {
      text << "  tactile.png not written: " << imprint.status().message() << "\n";
    }
  }
  return RenderSummary{text.str()};
}

}  // namespace aex::daemon
