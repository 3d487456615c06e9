// Vision and range mechanisms on their own data: dynamic thresholding and labelling of a
// 512 x 480 frame (scene 6, simulated; with the table's area, as the vision knowledge source
// calls it), alone and in turn with OpenCV's Otsu threshold plus labelling on the same frame,
// with the ratio; line
// fitting of a 1,000-point profile; and segmentation of a 200 x 200 range image next to its
// filtering alone (median + two Sobel passes, OpenCV), which shows what the region growing adds.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <random>

#include "base/heap.h"
#include "drivers/sim/camera.h"
#include "geometry/angles.h"
#include "in_turn.h"
#include "knowledge_sources/range/line_fit.h"
#include "knowledge_sources/range/segmentation.h"
#include "knowledge_sources/vision/localize.h"
#include "recording_reporter.h"

namespace {

using namespace aex::drivers::sim;

aex::drivers::CameraFrame Scene6Frame(aex::geometry::Box2* table_area = nullptr) {
  const std::string profiles = std::string(AEX_SOURCE_DIR) + "/rules/sensor_profiles.json";
  const Scene scene = *LoadSceneFile(std::string(AEX_SOURCE_DIR) + "/scenes/experiment-6.json",
                                     *LoadProfileKeys(profiles));
  if (table_area) {  // as the vision knowledge source gives it: the workspace, 2 mm inside
    const aex::geometry::Vec2 inside(0.002, 0.002);
    table_area->Extend(scene.workspace.min().head<2>() + inside);
    table_area->Extend(scene.workspace.max().head<2>() - inside);
  }
  const World world = *World::Create(scene);
  SimCamera camera(&world, *Profiles::Load(profiles, scene), nullptr);
  return *camera.Capture();
}

void BM_DynamicThresholdAndLabel(benchmark::State& state) {
  aex::knowledge_sources::vision::LocalizeOptions options;
  const auto frame = Scene6Frame(&options.table_area);
  for (auto _ : state) {
    auto found = aex::knowledge_sources::vision::LocalizeObjects(frame, 0.0, options);
    benchmark::DoNotOptimize(found->regions.data());
  }
}

// The aim's figure: the two in turn (bench/in_turn.h). Counters: each one's milliseconds and
// their ratio.
void BM_DynamicThresholdAgainstOtsu(benchmark::State& state) {
  aex::knowledge_sources::vision::LocalizeOptions options;
  const auto frame = Scene6Frame(&options.table_area);
  const cv::Mat image(frame.image.height, frame.image.width, CV_8UC1,
                      const_cast<uint8_t*>(frame.image.pixels.data()));
  cv::Mat binary, labels, stats, centroids;
  const aex::bench::InTurnTimes t = aex::bench::TimeInTurn(
      state,
      [&] {
        cv::threshold(image, binary, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
        benchmark::DoNotOptimize(
            cv::connectedComponentsWithStats(binary, labels, stats, centroids, 8, CV_32S));
        return true;
      },
      [&] {
        auto found = aex::knowledge_sources::vision::LocalizeObjects(frame, 0.0, options);
        if (found.ok()) benchmark::DoNotOptimize(found->regions.data());
        return found.ok();
      });
  state.counters["otsu_ms"] = t.PerCallUs(t.baseline_s, state) / 1000;
  state.counters["ours_ms"] = t.PerCallUs(t.ours_s, state) / 1000;
  state.counters["ratio"] = t.baseline_s > 0 ? t.ours_s / t.baseline_s : 0;
}

void BM_LineFit1000(benchmark::State& state) {
  std::mt19937 rng(1);
  std::normal_distribution<double> noise(0.0, 0.00005);
  std::vector<aex::geometry::Vec2> p;
  for (int i = 0; i < 1000; ++i) {
    const double x = 0.00014 * i;
    const double h = x < 0.04   ? 0.0
                     : x < 0.08 ? 0.5 * (x - 0.04)
                     : x < 0.11 ? 0.02
                                : 0.02 - (x - 0.11);
    p.emplace_back(x, std::max(0.0, h) + noise(rng));
  }
  for (auto _ : state)
    benchmark::DoNotOptimize(aex::knowledge_sources::range::FitProfile(p).data());
}

// 200 x 200 readings 1 mm apart: a wedge (two faces at 30 deg), a box and a ramp on the table.
aex::knowledge_sources::range::RangeImage RangeImage200() {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.00005);
  aex::knowledge_sources::range::RangeImage img;
  img.rows = img.cols = 200;
  const double slope = std::tan(aex::geometry::Radians(30));
  for (int r = 0; r < 200; ++r) {
    for (int c = 0; c < 200; ++c) {
      const double x = 0.001 * c, y = 0.001 * r;
      double z = 0;
      if (x > 0.02 && x < 0.09 && y > 0.02 && y < 0.08) z = slope * (0.03 - std::abs(y - 0.05));
      if (x > 0.12 && x < 0.18 && y > 0.03 && y < 0.07) z = 0.03;
      if (x > 0.03 && x < 0.17 && y > 0.12 && y < 0.18) z = 0.2 * (x - 0.03);
      img.z.push_back(static_cast<float>(z + noise(rng)));
    }
  }
  return img;
}

void BM_Segment200(benchmark::State& state) {
  const auto img = RangeImage200();
  for (auto _ : state) {
    auto seg = aex::knowledge_sources::range::SegmentRangeImage(img, 0.0);
    benchmark::DoNotOptimize(seg.regions.data());
  }
}

void BM_FilterOnly200(benchmark::State& state) {
  const auto img = RangeImage200();
  const cv::Mat z(200, 200, CV_32F, const_cast<float*>(img.z.data()));
  cv::Mat smooth, dx, dy;
  for (auto _ : state) {
    cv::medianBlur(z, smooth, 3);
    cv::Sobel(smooth, dx, CV_32F, 1, 0, 3);
    cv::Sobel(smooth, dy, CV_32F, 0, 1, 3);
    benchmark::DoNotOptimize(dy.data);
  }
}

BENCHMARK(BM_DynamicThresholdAndLabel)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DynamicThresholdAgainstOtsu)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LineFit1000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Segment200)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FilterOnly200)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  aex::KeepHeap();  // as aexd runs
  return aex::bench::RunAndSummarize(argc, argv, [](const aex::bench::RecordingReporter& r) {
    const std::string paired = "BM_DynamicThresholdAgainstOtsu";
    std::printf(
        "\ndynamic thresholds + labelling %.3f ms, Otsu + labelling %.3f ms, ratio %.2f (in "
        "turn)\n",
        r.Counter(paired, "ours_ms"), r.Counter(paired, "otsu_ms"), r.Counter(paired, "ratio"));
    std::printf("line fitting of a 1,000-point profile %.3f ms\n", r.Time("BM_LineFit1000"));
    const double seg = r.Time("BM_Segment200"), filter = r.Time("BM_FilterOnly200");
    std::printf(
        "segmentation of a 200 x 200 range image %.3f ms, its filtering alone %.3f ms, ratio "
        "%.2f\n",
        seg, filter, filter > 0 ? seg / filter : 0.0);
  });
}
