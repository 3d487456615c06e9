#include "drivers/sim/camera.h"

#include <algorithm>
#include <cmath>

namespace aex::drivers::sim {

namespace {
constexpr double kTableAlbedo = 0.3;
constexpr double kAmbient = 0.25;
}  // namespace

SimCamera::SimCamera(const World* world, const Profiles& p, double* robot_time_s)
    : world_(world),
      noise_(p.sensor("vision", "grey_noise")),
      lighting_(world->scene().lighting),
      shadows_(p.sensor("vision", "shadows") > 0.5),
      light_(Vec3(0.3, 0.2, 1.0).normalized()),
      faults_(world->scene(), "vision"),
      rng_(world->Stream("vision")),
      robot_time_s_(robot_time_s) {
  intrinsics_.width = static_cast<int>(p.sensor("vision", "width_px"));
  intrinsics_.height = static_cast<int>(p.sensor("vision", "height_px"));
  intrinsics_.fx = intrinsics_.fy = p.sensor("vision", "focal_px");
  intrinsics_.cx = intrinsics_.width / 2.0;
  intrinsics_.cy = intrinsics_.height / 2.0;
  const auto& ws = world->scene().workspace;
  const Vec3 at(ws.Center().x(), ws.Center().y(), ws.min().z() + p.sensor("vision", "height_above_table_m"));
  // Camera +z down the optical axis, +x along the robot's +x, +y along the robot's -y.
  true_pose_ = Pose::FromRpy(at, M_PI, 0, 0);
  std::normal_distribution<double> g(0.0, 1.0);
  const Vec3 axis = Vec3(g(rng_), g(rng_), g(rng_)).normalized();
  const Vec3 shift = Vec3(g(rng_), g(rng_), g(rng_)).normalized() * p.sensor("vision", "calibration_m");
  reported_pose_ = true_pose_ * Pose(Eigen::Quaterniond(Eigen::AngleAxisd(
                                         p.sensor("vision", "calibration_deg") * M_PI / 180, axis)),
                                     shift);
}

Result<CameraFrame> SimCamera::Capture() {
  AEX_RETURN_IF_ERROR(faults_.Use(rng_));
  CameraFrame frame;
  frame.intrinsics = intrinsics_;
  frame.base_T_camera = reported_pose_;
  GreyImage& img = frame.image;
  img.width = intrinsics_.width;
  img.height = intrinsics_.height;
  img.pixels.assign(static_cast<size_t>(img.width) * img.height, 0);
  std::normal_distribution<double> noise(0.0, noise_);
  const Vec3 origin = true_pose_.translation();
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      const Vec3 dir_cam((x + 0.5 - intrinsics_.cx) / intrinsics_.fx,
                         (y + 0.5 - intrinsics_.cy) / intrinsics_.fy, 1.0);
      const geometry::Ray ray(origin, true_pose_.Rotate(dir_cam));
      double grey = 0;
      if (auto hit = world_->Cast(ray, 10.0)) {
        const double albedo = hit->object >= 0 ? world_->scene().objects[hit->object].albedo : kTableAlbedo;
        double light = std::max(0.0, hit->normal.dot(light_));
        if (shadows_ && light > 0) {
          const geometry::Ray to_light(hit->point + 1e-6 * hit->normal, light_);
          if (world_->Cast(to_light, 5.0)) light = 0;
        }
        grey = 255.0 * albedo * lighting_ * (kAmbient + (1 - kAmbient) * light);
      }
      grey += noise(rng_);
      img.pixels[static_cast<size_t>(y) * img.width + x] =
          static_cast<uint8_t>(std::clamp(std::lround(grey), 0l, 255l));
    }
  }
  if (robot_time_s_) *robot_time_s_ += 0.1;
  return frame;
}

}  // namespace aex::drivers::sim
