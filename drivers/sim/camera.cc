#include "drivers/sim/camera.h"

#include <algorithm>
#include <cmath>

#include "geometry/angles.h"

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
  const Vec3 at(ws.Center().x(), ws.Center().y(),
                ws.min().z() + p.sensor("vision", "height_above_table_m"));
  // Camera +z down the optical axis, +x along the robot's +x, +y along the robot's -y.
  true_pose_ = Pose::FromRpy(at, M_PI, 0, 0);
  std::normal_distribution<double> g(0.0, 1.0);
  const Vec3 axis = Vec3(g(rng_), g(rng_), g(rng_)).normalized();
  const Vec3 shift =
      Vec3(g(rng_), g(rng_), g(rng_)).normalized() * p.sensor("vision", "calibration_m");
  reported_pose_ =
      true_pose_ * Pose(Eigen::Quaterniond(Eigen::AngleAxisd(
                            geometry::Radians(p.sensor("vision", "calibration_deg")), axis)),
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
  const Vec3 origin = true_pose_.translation();
  // Which objects each pixel can see: the image rectangles of their bounding boxes.
  struct Rect {
    int x0, y0, x1, y1;
  };
  std::vector<Rect> rects;
  const Pose camera_T_base = true_pose_.Inverse();
  for (size_t k = 0; k < world_->object_count(); ++k) {
    const geometry::Box3 b = world_->ObjectBounds(static_cast<int>(k));
    Rect r{img.width, img.height, -1, -1};
    for (int corner = 0; corner < 8; ++corner) {
      const Vec3 x(corner & 1 ? b.max().x() : b.min().x(), corner & 2 ? b.max().y() : b.min().y(),
                   corner & 4 ? b.max().z() : b.min().z());
      const Vec3 p = camera_T_base * x;
      if (p.z() <= 1e-6) {  // behind the camera: give up culling this object
        r = Rect{0, 0, img.width - 1, img.height - 1};
        break;
      }
      const double u = intrinsics_.fx * p.x() / p.z() + intrinsics_.cx;
      const double v = intrinsics_.fy * p.y() / p.z() + intrinsics_.cy;
      r.x0 = std::min(r.x0, static_cast<int>(std::floor(u)) - 1);
      r.y0 = std::min(r.y0, static_cast<int>(std::floor(v)) - 1);
      r.x1 = std::max(r.x1, static_cast<int>(std::ceil(u)) + 1);
      r.y1 = std::max(r.y1, static_cast<int>(std::ceil(v)) + 1);
    }
    rects.push_back(r);
  }
  // Grey-level noise from a table of normal quantiles indexed by a fast generator: the same
  // for the same seed, and cheap enough for 250,000 pixels.
  static const std::vector<double> quantiles = [] {
    std::vector<double> q(4096);
    std::mt19937_64 g(12345);
    std::normal_distribution<double> n(0.0, 1.0);
    for (double& v : q) v = n(g);
    return q;
  }();
  uint64_t state = rng_() | 1;
  std::vector<int> candidates;
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      candidates.clear();
      for (size_t k = 0; k < rects.size(); ++k) {
        const Rect& r = rects[k];
        if (x >= r.x0 && x <= r.x1 && y >= r.y0 && y <= r.y1)
          candidates.push_back(static_cast<int>(k));
      }
      const Vec3 dir_cam((x + 0.5 - intrinsics_.cx) / intrinsics_.fx,
                         (y + 0.5 - intrinsics_.cy) / intrinsics_.fy, 1.0);
      const geometry::Ray ray(origin, true_pose_.Rotate(dir_cam));
      double grey = 0;
      if (auto hit = world_->Cast(ray, 10.0, &candidates)) {
        const double albedo =
            hit->object >= 0 ? world_->scene().objects[hit->object].albedo : kTableAlbedo;
        double light = std::max(0.0, hit->normal.dot(light_));
        if (shadows_ && light > 0) {
          const geometry::Ray to_light(hit->point + 1e-6 * hit->normal, light_);
          if (world_->Cast(to_light, 5.0)) light = 0;
        }
        grey = 255.0 * albedo * lighting_ * (kAmbient + (1 - kAmbient) * light);
      }
      state ^= state << 13;
      state ^= state >> 7;
      state ^= state << 17;
      grey += noise_ * quantiles[state & 4095];
      img.pixels[static_cast<size_t>(y) * img.width + x] =
          static_cast<uint8_t>(std::clamp(std::lround(grey), 0l, 255l));
    }
  }
  if (robot_time_s_) *robot_time_s_ += 0.1;
  return frame;
}

}  // namespace aex::drivers::sim
