// The evidence: the reference's experiments explored by the code as it is, written as
// docs/experiments.md with its pictures (scripts/evidence.sh runs it).
//
//   build/bin/evidence [--docs DIR] [--work DIR] [--stamp TEXT] [--sweep-draws N]
//                      [--performance REPETITIONS]
//
// --docs: where experiments.md and experiments/ go (docs/ of the checkout by default); --work:
// the databases and scenes made on the way (a temporary directory by default); --stamp: when,
// where and from what commit, as the document's first lines say. Exits 1 when a scene cannot
// be explored or a file written, 3 when a figure misses its aim (the document is written).
// --sweep-draws: the noise sweep's draws a scene and level (5; 0 leaves the sweep out).
// --performance: also runs the benchmarks (build/bin/*_bench), the median of REPETITIONS runs
// each, and writes docs/performance.md.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "evidence/experiments.h"
#include "evidence/performance.h"
#include "evidence/sweep.h"

int main(int argc, char** argv) {
  aex::evidence::ExperimentsOptions o;
  o.paths.source_dir = AEX_SOURCE_DIR;
  o.paths.plugin_dir = AEX_PLUGIN_DIR;
  std::string docs = o.paths.source_dir + "/docs";
  o.work_dir = (std::filesystem::temp_directory_path() / "aex-evidence").string();
  o.stamp = "no date given";
  int sweep_draws = 5;
  int repetitions = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 < argc && a == "--docs") {
      docs = argv[++i];
    } else if (i + 1 < argc && a == "--work") {
      o.work_dir = argv[++i];
    } else if (i + 1 < argc && a == "--stamp") {
      o.stamp = argv[++i];
    } else if (i + 1 < argc && a == "--performance") {
      repetitions = std::max(1, std::atoi(argv[++i]));
    } else if (i + 1 < argc && a == "--sweep-draws") {
      sweep_draws = std::max(0, std::atoi(argv[++i]));
    } else {
      std::fprintf(stderr,
                   "usage: evidence [--docs DIR] [--work DIR] [--stamp TEXT] [--sweep-draws N] "
                   "[--performance REPETITIONS]\n");
      return 2;
    }
  }
  o.picture_dir = docs + "/experiments";
  o.picture_link = "experiments";
  aex::Result<aex::evidence::Experiments> e = aex::evidence::RunExperiments(o);
  if (!e.ok()) {
    std::fprintf(stderr, "evidence: %s\n", e.status().message().c_str());
    return 1;
  }
  std::string markdown = e->markdown;
  if (sweep_draws > 0) {
    aex::evidence::SweepOptions s;
    s.paths = o.paths;
    s.work_dir = o.work_dir;
    s.picture_dir = o.picture_dir;
    s.picture_link = o.picture_link;
    s.draws = sweep_draws;
    aex::Result<aex::evidence::Sweep> sweep = aex::evidence::RunSweep(s);
    if (!sweep.ok()) {
      std::fprintf(stderr, "evidence: the noise sweep: %s\n", sweep.status().message().c_str());
      return 1;
    }
    markdown += sweep->markdown;
  }
  const std::string path = docs + "/experiments.md";
  std::ofstream out(path);
  out << markdown;
  if (!out) {
    std::fprintf(stderr, "evidence: cannot write %s\n", path.c_str());
    return 1;
  }
  if (repetitions > 0) {
    aex::evidence::PerformanceOptions p;
    p.bench_dir = AEX_BENCH_DIR;
    p.work_dir = o.work_dir + "/bench";
    p.repetitions = repetitions;
    p.stamp = o.stamp;
    aex::Result<std::string> doc = aex::evidence::RunPerformance(p);
    if (!doc.ok()) {
      std::fprintf(stderr, "evidence: the benchmarks: %s\n", doc.status().message().c_str());
      return 1;
    }
    std::ofstream perf(docs + "/performance.md");
    perf << *doc;
    if (!perf) {
      std::fprintf(stderr, "evidence: cannot write %s/performance.md\n", docs.c_str());
      return 1;
    }
    std::fprintf(stderr, "%s/performance.md written\n", docs.c_str());
  }
  int missed = 0;
  for (const aex::evidence::Check& c : e->checks) {
    if (!c.ok())
      std::fprintf(stderr, "not met: %s, %s\n", c.scene.c_str(), c.Text().c_str()), ++missed;
  }
  std::fprintf(stderr, "%s written: %zu checks, %d not met\n", path.c_str(), e->checks.size(),
               missed);
  return missed > 0 ? 3 : 0;
}
