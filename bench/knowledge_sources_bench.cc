// Vision and range mechanisms on their own data: dynamic thresholding and labelling of a
// 512 x 480 frame (scene 6, simulated) next to OpenCV's Otsu threshold plus labelling on the
// same frame, with the ratio; and line fitting of a 1,000-point profile.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <random>

#include "drivers/sim/camera.h"
#include "knowledge_sources/range/line_fit.h"
#include "knowledge_sources/vision/localize.h"
#include "recording_reporter.h"

namespace {

using namespace aex::drivers::sim;

aex::drivers::CameraFrame Scene6Frame() {
  const std::string profiles = std::string(AEX_SOURCE_DIR) + "/rules/sensor_profiles.json";
  const Scene scene = *LoadSceneFile(std::string(AEX_SOURCE_DIR) + "/scenes/experiment-6.json",
                                     *LoadProfileKeys(profiles));
  const World world = *World::Create(scene);
  SimCamera camera(&world, *Profiles::Load(profiles, scene), nullptr);
  return *camera.Capture();
}

void BM_DynamicThresholdAndLabel(benchmark::State& state) {
  const auto frame = Scene6Frame();
  for (auto _ : state) {
    auto found = aex::knowledge_sources::vision::LocalizeObjects(frame, 0.0);
    benchmark::DoNotOptimize(found->regions.data());
  }
}

void BM_OtsuAndLabel(benchmark::State& state) {
  const auto frame = Scene6Frame();
  const cv::Mat image(frame.image.height, frame.image.width, CV_8UC1,
                      const_cast<uint8_t*>(frame.image.pixels.data()));
  cv::Mat binary, labels, stats, centroids;
  for (auto _ : state) {
    cv::threshold(image, binary, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
    const int n = cv::connectedComponentsWithStats(binary, labels, stats, centroids, 8, CV_32S);
    benchmark::DoNotOptimize(n);
  }
}

void BM_LineFit1000(benchmark::State& state) {
  std::mt19937 rng(1);
  std::normal_distribution<double> noise(0.0, 0.00005);
  std::vector<aex::geometry::Vec2> p;
  for (int i = 0; i < 1000; ++i) {
    const double x = 0.00014 * i;
    const double h = x < 0.04 ? 0.0 : x < 0.08 ? 0.5 * (x - 0.04) : x < 0.11 ? 0.02 : 0.02 - (x - 0.11);
    p.emplace_back(x, std::max(0.0, h) + noise(rng));
  }
  for (auto _ : state) benchmark::DoNotOptimize(aex::knowledge_sources::range::FitProfile(p).data());
}

BENCHMARK(BM_DynamicThresholdAndLabel)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OtsuAndLabel)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LineFit1000)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  return aex::bench::RunAndSummarize(argc, argv, [](const aex::bench::RecordingReporter& r) {
    const double ours = r.Time("BM_DynamicThresholdAndLabel"), otsu = r.Time("BM_OtsuAndLabel");
    std::printf("\ndynamic thresholds + labelling %.3f ms, Otsu + labelling %.3f ms, ratio %.2f\n",
                ours, otsu, otsu > 0 ? ours / otsu : 0.0);
    std::printf("line fitting of a 1,000-point profile %.3f ms\n", r.Time("BM_LineFit1000"));
  });
}
