// Two implementations of one job timed in turn: each iteration of a benchmark runs the baseline
// once and ours once, each timed on its own. On this virtual machine the speed of the same code
// changes by tens of percent from one second to the next (another guest's load); run apart, two
// benchmarks meet different moods and their ratio drifts between runs (0.6-1.0 for the store,
// 1.57-2.17 for the modeler, 1.77-2.08 for vision, the same code each time). In turn, both meet
// the same.
#pragma once

#include <benchmark/benchmark.h>

#include <chrono>

namespace aex::bench {

// Seconds each side took over the iterations.
struct InTurnTimes {
  double baseline_s = 0, ours_s = 0;
  double PerCallUs(double seconds, const benchmark::State& state) const {
    return state.iterations() > 0 ? 1e6 * seconds / static_cast<double>(state.iterations()) : 0;
  }
};

// Runs the benchmark's loop with `baseline()` then `ours()` each iteration. Each returns false
// when it failed (the benchmark is then skipped with an error).
template <typename Baseline, typename Ours>
InTurnTimes TimeInTurn(benchmark::State& state, Baseline baseline, Ours ours) {
  using Clock = std::chrono::steady_clock;
  Clock::duration a{}, b{};
  for (auto _ : state) {
    const Clock::time_point t0 = Clock::now();
    const bool base_ok = baseline();
    const Clock::time_point t1 = Clock::now();
    const bool ours_ok = ours();
    const Clock::time_point t2 = Clock::now();
    if (!base_ok || !ours_ok) {
      state.SkipWithError(base_ok ? "ours failed" : "the baseline failed");
      break;
    }
    a += t1 - t0;
    b += t2 - t1;
  }
  return {std::chrono::duration<double>(a).count(), std::chrono::duration<double>(b).count()};
}

}  // namespace aex::bench
