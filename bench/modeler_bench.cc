// Half-space intersection of N planes tangent to a sphere: the modeler's clipping method next
// to Qhull's in-process half-space intersection (libqhull_r) in the same run, and the
// reference's triple intersection (O(N^4), up to N = 100 only). Prints our time over Qhull's.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "../tests/support/qhull_halfspaces.h"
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

void BM_Clipping(benchmark::State& state) {
  const auto in = aex::modeler::ExactPlanes(TangentPlanes(static_cast<int>(state.range(0))));
  for (auto _ : state) {
    auto m = aex::modeler::BuildByClipping(in);
    if (!m.ok()) state.SkipWithError(m.message.c_str());
    benchmark::DoNotOptimize(m.polyhedron.vertices.data());
  }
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

BENCHMARK(BM_Qhull)->Arg(10)->Arg(100)->Arg(1000)->Arg(10000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Clipping)->Arg(10)->Arg(100)->Arg(1000)->Arg(10000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_TripleIntersection)->Arg(10)->Arg(30)->Arg(100)->Unit(benchmark::kMicrosecond);

void PrintRatios(const aex::bench::RecordingReporter& r) {
  std::printf("\n    N |   qhull us | clipping us | clipping/qhull | triple us | triple/qhull\n");
  for (const char* n : {"10", "100", "1000", "10000"}) {
    const double q = r.Time("BM_Qhull/" + std::string(n));
    const double c = r.Time("BM_Clipping/" + std::string(n));
    const double t = r.Time("BM_TripleIntersection/" + std::string(n));
    std::printf("%5s | %10.2f | %11.2f | %14.2f |", n, q, c, q > 0 ? c / q : 0.0);
    if (t > 0)
      std::printf(" %9.1f | %12.1f\n", t, t / q);
    else
      std::printf("         - |            -\n");
  }
}

}  // namespace

int main(int argc, char** argv) { return aex::bench::RunAndSummarize(argc, argv, PrintRatios); }
