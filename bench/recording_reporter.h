// A console reporter that also remembers each run's results by benchmark name, so that a
// benchmark program can print its comparison table (and ratios) after the usual output.
#pragma once

#include <benchmark/benchmark.h>

#include <map>
#include <string>
#include <vector>

namespace aex::bench {

class RecordingReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      time_[r.benchmark_name()] = r.GetAdjustedRealTime();
      auto it = r.counters.find("items_per_second");
      if (it != r.counters.end()) rate_[r.benchmark_name()] = it->second.value;
      for (const auto& [name, counter] : r.counters)
        counter_[r.benchmark_name() + "#" + name] = counter.value;
    }
  }
  // Real time per iteration in the benchmark's unit, or items per second; 0 when not run.
  double Time(const std::string& name) const { return Find(time_, name); }
  double Rate(const std::string& name) const { return Find(rate_, name); }
  // A user counter of the last run of a benchmark; 0 when not run.
  double Counter(const std::string& name, const std::string& counter) const {
    return Find(counter_, name + "#" + counter);
  }

 private:
  static double Find(const std::map<std::string, double>& m, const std::string& name) {
    auto it = m.find(name);
    return it == m.end() ? 0.0 : it->second;
  }
  std::map<std::string, double> time_;
  std::map<std::string, double> rate_;
  std::map<std::string, double> counter_;
};

// Runs the benchmarks named on the command line with a RecordingReporter, then `summary` with
// it (to print the comparison). Returns main's exit code.
template <typename Summary>
int RunAndSummarize(int argc, char** argv, Summary summary) {
  benchmark::Initialize(&argc, argv);
  RecordingReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  summary(reporter);
  benchmark::Shutdown();
  return 0;
}

}  // namespace aex::bench
