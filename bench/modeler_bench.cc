// Half-space intersection of N planes tangent to a sphere: the modeler's clipping method next
// to Qhull's in-process half-space intersection (libqhull_r) in the same run, and the
// reference's triple intersection (O(N^4), up to N = 100 only). Prints our time over Qhull's,
// the two timed in turn (BM_ClippingAgainstQhull).
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "../tests/support/qhull_halfspaces.h"
#include "in_turn.h"
#include "modeler/halfspace_modeler.h"
#include "recording_reporter.h"

namespace {

using aex::geometry::Plane;
using aex::geometry::Vec3;

// N planes tangent to a sphere of radius 5 cm about (0.15, 0.15, 0.1), evenly spread
// (a Fibonacci sphere), in a shuffled order.
std::vector<Plane> TangentPlanes(int n) {
  const Vec3 centre(0.15, 0.15, 0.1);
  std::vector<Plane> planes;
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / n;
    const double r = std::sqrt(1.0 - z * z);
    const Vec3 dir(r * std::cos(golden * i), r * std::sin(golden * i), z);
    planes.push_back(*Plane::FromPointNormal(centre + 0.05 * dir, dir));
  }
  std::shuffle(planes.begin(), planes.end(), std::mt19937(7));
  return planes;
}

void BM_Qhull(benchmark::State& state) {
  const auto planes = TangentPlanes(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    auto v = aex::testing::QhullHalfspaceVertices(planes, Vec3(0.15, 0.15, 0.1));
    if (!v) state.SkipWithError("qhull failed");
    benchmark::DoNotOptimize(v->data());
  }
}

void BM_TripleIntersection(benchmark::State& state) {
  const auto in = aex::modeler::ExactPlanes(TangentPlanes(static_cast<int>(state.range(0))));
  for (auto _ : state) {
    auto m = aex::modeler::BuildByTripleIntersection(in);
    if (!m.ok()) state.SkipWithError(m.message.c_str());
    benchmark::DoNotOptimize(m.polyhedron.vertices.data());
  }
}

// The aim's figure: the two in turn (bench/in_turn.h). Counters: each one's microseconds and
// their ratio.
void BM_ClippingAgainstQhull(benchmark::State& state) {
  const auto planes = TangentPlanes(static_cast<int>(state.range(0)));
  const auto in = aex::modeler::ExactPlanes(planes);
  const aex::bench::InTurnTimes t = aex::bench::TimeInTurn(
      state,
      [&] {
        auto v = aex::testing::QhullHalfspaceVertices(planes, Vec3(0.15, 0.15, 0.1));
        if (v) benchmark::DoNotOptimize(v->data());
        return v.has_value();
      },
      [&] {
        auto m = aex::modeler::BuildByClipping(in);
        benchmark::DoNotOptimize(m.polyhedron.vertices.data());
        return m.ok();
      });
  state.counters["qhull_us"] = t.PerCallUs(t.baseline_s, state);
  state.counters["clipping_us"] = t.PerCallUs(t.ours_s, state);
  state.counters["ratio"] = t.baseline_s > 0 ? t.ours_s / t.baseline_s : 0;
}

BENCHMARK(BM_Qhull)->Arg(10)->Arg(100)->Arg(1000)->Arg(10000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_TripleIntersection)->Arg(10)->Arg(30)->Arg(100)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ClippingAgainstQhull)
    ->Arg(10)
    ->Arg(100)
    ->Arg(1000)
    ->Arg(10000)
    ->Unit(benchmark::kMicrosecond);

void PrintRatios(const aex::bench::RecordingReporter& r) {
  std::printf("\n    N |   qhull us | clipping us | clipping/qhull | triple us | triple/qhull\n");
  for (const char* n : {"10", "100", "1000", "10000"}) {
    const std::string paired = "BM_ClippingAgainstQhull/" + std::string(n);
    const double q = r.Counter(paired, "qhull_us");
    const double c = r.Counter(paired, "clipping_us");
    const double t = r.Time("BM_TripleIntersection/" + std::string(n));
    std::printf("%5s | %10.2f | %11.2f | %14.2f |", n, q, c, r.Counter(paired, "ratio"));
    if (t > 0)
      std::printf(" %9.1f | %12.1f\n", t, t / q);
    else
      std::printf("         - |            -\n");
  }
}

}  // namespace

int main(int argc, char** argv) { return aex::bench::RunAndSummarize(argc, argv, PrintRatios); }
