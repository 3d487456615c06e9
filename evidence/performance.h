// docs/performance.md: the benchmarks run side by side with their baselines, each figure the
// median of several repetitions and each comparison a ratio with its aim: the blackboard's store
// against plain SQLite inserts, the modeler against Qhull, vision against Otsu's threshold, the
// scheduler's decision time against the number of activations, the service against a minimal
// Asio line server.
//
// Not thread-safe (runs the benchmark programs as child processes, one after another).
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "base/status.h"

namespace aex::evidence {

struct PerformanceOptions {
  std::string bench_dir;  // where the benchmark programs are (build/bin)
  std::string work_dir;   // their JSON outputs
  int repetitions = 5;
  std::string stamp;  // when, where and from what
};

// Runs blackboard_bench, modeler_bench, knowledge_sources_bench, scheduler_bench (Google
// Benchmark, `repetitions` each, medians) and service_bench, and writes the document. Errors: a
// program missing or failing, an output that is not what Google Benchmark writes.
Result<std::string> RunPerformance(const PerformanceOptions& options);

// The document from the benchmarks' JSON outputs (by program name, as --benchmark_out writes
// them) and service_bench's report (its standard output). Errors: a benchmark the document
// needs missing from the outputs.
Result<std::string> PerformanceMarkdown(const std::map<std::string, nlohmann::json>& outputs,
                                        const std::string& service_report, const std::string& stamp,
                                        int repetitions);

}  // namespace aex::evidence
