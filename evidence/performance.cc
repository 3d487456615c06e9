#include "evidence/performance.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "evidence/format.h"

namespace aex::evidence {

namespace {

using nlohmann::json;

std::string Met(bool ok) { return ok ? "met" : "**not met**"; }

// The median of one benchmark of a program's output: its real time in microseconds and its
// items per second (0 when it counts none).
struct Median {
  double us = 0, per_s = 0;
  json entry;  // the whole entry, for its counters
  double Counter(const char* name) const { return entry.value(name, 0.0); }
};

Result<Median> Find(const std::map<std::string, json>& outputs, const std::string& program,
                    const std::string& name) {
  const auto it = outputs.find(program);
  if (it == outputs.end()) return NotFound("no output of " + program);
  for (const json& b : it->second.value("benchmarks", json::array())) {
    if (b.value("run_name", "") != name) continue;
    // With repetitions the median aggregate; a single run is its own median.
    if (b.value("run_type", "") == "aggregate" && b.value("aggregate_name", "") != "median")
      continue;
    const std::string unit = b.value("time_unit", "ns");
    const double scale = unit == "ns" ? 1e-3 : unit == "us" ? 1 : unit == "ms" ? 1e3 : 1e6;
    return Median{b.value("real_time", 0.0) * scale, b.value("items_per_second", 0.0), b};
  }
  return NotFound(program + ": no benchmark " + name + " in its output");
}

// Runs a command, its standard output returned. Errors: a command that fails.
Result<std::string> Command(const std::string& command) {
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return Unavailable("cannot run " + command);
  std::string out;
  char buf[4096];
  size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, pipe)) > 0) out.append(buf, n);
  const int status = ::pclose(pipe);
  if (status != 0)
    return Unavailable(command + " failed (exit status " + std::to_string(status) + ")");
  return out;
}

}  // namespace

Result<std::string> PerformanceMarkdown(const std::map<std::string, json>& outputs,
                                        const std::string& service_report, const std::string& stamp,
                                        int repetitions) {
  std::string md =
      "# Performance\n\nThe benchmarks (`bench/`) run side by side with their baselines in one "
      "run of each program, each figure the median of " +
      std::to_string(repetitions) +
      " repetitions (the repetitions of a program's benchmarks interleaved in a random order, so a"
      " slower or faster spell of the machine falls on each side alike), each comparison a ratio."
      " Made by "
      "`scripts/evidence.sh` (" +
      stamp + "); do not edit it by hand.\n";

  // The store.
  md +=
      "\n## The blackboard's store against plain SQLite inserts\n\nDescriptors written per "
      "second through the blackboard (one durable transaction an action, as aexd writes them) "
      "against a plain loop of prepared SQLite inserts into an equivalent table, one "
      "transaction a batch, the same WAL and synchronous=FULL settings: the two one action each "
      "in turn, each timed on its own, so that both meet the disk in the same mood (run one "
      "after the other, the ratio varied from 0.6 to 1.0 between runs of the same code on this "
      "machine); the ratio is the median of the repetitions' ratios. Beside them, the blackboard "
      "alone while a reader thread takes snapshots without pause, against the blackboard alone "
      "(not in turn: its own runs). Aim: at least 0.8 of the plain loop at every size.\n\n"
      "| descriptors an action | plain inserts/s | blackboard/s | ratio | blackboard alone/s | "
      "with a reader/s | ratio | aim |\n|---|---|---|---|---|---|---|---|\n";
  for (int n : {1, 10, 1000}) {
    const std::string arg = "/" + std::to_string(n) + "/real_time";
    Result<Median> paired = Find(outputs, "blackboard_bench", "BM_BlackboardAgainstPlain" + arg);
    Result<Median> alone = Find(outputs, "blackboard_bench", "BM_BlackboardCommit" + arg);
    Result<Median> reading =
        Find(outputs, "blackboard_bench", "BM_BlackboardCommitWhileReading" + arg);
    for (const auto* r : {&paired, &alone, &reading}) {
      if (!r->ok()) return r->status();
    }
    const double ratio = paired->Counter("ratio");
    md += "| " + std::to_string(n) + " | " + Num(paired->Counter("plain_per_s"), 0) + " | " +
          Num(paired->Counter("blackboard_per_s"), 0) + " | " + Num(ratio, 2) + " | " +
          Num(alone->per_s, 0) + " | " + Num(reading->per_s, 0) + " | " +
          Num(reading->per_s / alone->per_s, 2) + " | " + Met(ratio >= 0.8) + " |\n";
  }

  // The modeler.
  md +=
      "\n## The half-space modeler against Qhull\n\nN random planes tangent to a sphere to a "
      "polytope: ours by clipping a box against Qhull's halfspace intersection (`libqhull_r`), "
      "the two in turn, each timed on its own (the ratio the median of the repetitions'); and "
      "the reference's triple intersection (every three planes, O(N^4)) in runs of its own, "
      "against Qhull's own runs; microseconds. Aim: faster than Qhull up to N = 100, within 2x "
      "at 1,000.\n\n| N | Qhull µs | clipping µs | ratio | triple intersection µs | ratio | aim "
      "|\n|---|---|---|---|---|---|---|\n";
  for (int n : {10, 100, 1000, 10000}) {
    const std::string arg = "/" + std::to_string(n);
    Result<Median> paired = Find(outputs, "modeler_bench", "BM_ClippingAgainstQhull" + arg);
    Result<Median> qhull = Find(outputs, "modeler_bench", "BM_Qhull" + arg);
    if (!paired.ok()) return paired.status();
    if (!qhull.ok()) return qhull.status();
    Result<Median> triple = Find(outputs, "modeler_bench", "BM_TripleIntersection" + arg);
    const double ratio = paired->Counter("ratio");
    const std::string aim = n <= 100 ? Met(ratio < 1) : n == 1000 ? Met(ratio <= 2) : "—";
    md += "| " + std::to_string(n) + " | " + Num(paired->Counter("qhull_us"), 1) + " | " +
          Num(paired->Counter("clipping_us"), 1) + " | " + Num(ratio, 2) + " | " +
          (triple.ok() ? Num(triple->us, 1) : "—") + " | " +
          (triple.ok() ? Num(triple->us / qhull->us, 2) : "—") + " | " + aim + " |\n";
  }

  // Vision.
  {
    Result<Median> paired =
        Find(outputs, "knowledge_sources_bench", "BM_DynamicThresholdAgainstOtsu");
    if (!paired.ok()) return paired.status();
    const double ratio = paired->Counter("ratio");
    md +=
        "\n## Vision against Otsu's threshold\n\nScene 6's camera image (512 x 480) to object "
        "regions: ours (`LocalizeObjects`: the dynamic thresholds of section 4.1, the table's "
        "class, shadows, the dark around the table, thin regions, labelling; given the table's "
        "area as the vision knowledge source gives it, so that only the part of the image it is "
        "seen in is looked at) against OpenCV's Otsu threshold and labelling of the whole "
        "image, the two in turn, each timed on its own. Aim: within 2x.\n\n| ours ms | Otsu ms | "
        "ratio | aim |\n|---|---|---|---|\n| " +
        Num(paired->Counter("ours_ms"), 3) + " | " + Num(paired->Counter("otsu_ms"), 3) + " | " +
        Num(ratio, 2) + " | " + Met(ratio <= 2) + " |\n";
  }

  // Decisions.
  md +=
      "\n## Decision time against the activations\n\nOne decision of the scheduler (rating "
      "and choosing from an agenda over a blackboard of 50 objects, with its explanation) "
      "against the number of activations offered, and against the 0.5 s the arm takes to "
      "settle after a move. Aim: under 1 ms for 100.\n\n"
      "| activations | ms a decision | of an arm's settle | aim |\n|---|---|---|---|\n";
  for (int n : {10, 100, 1000}) {
    Result<Median> d = Find(outputs, "scheduler_bench", "BM_Decide/" + std::to_string(n));
    if (!d.ok()) return d.status();
    md += "| " + std::to_string(n) + " | " + Num(d->us / 1000, 3) + " | " +
          Num(d->us / 1e6 / 0.5 * 100, 3) + " % | " + (n == 100 ? Met(d->us < 1000) : "—") + " |\n";
  }

  md += "\n## The service against a line server\n\n`service_bench` (its own medians of " +
        std::to_string(repetitions) +
        " repetitions): requests on one connection to `aexd serve` against a minimal Boost.Asio "
        "server answering each line with as many bytes, and an exploration with 0-100 "
        "subscribers to its events.\n\n```\n" +
        service_report + "```\n";
  return md;
}

Result<std::string> RunPerformance(const PerformanceOptions& o) {
  std::error_code ec;
  std::filesystem::create_directories(o.work_dir, ec);
  std::map<std::string, json> outputs;
  for (const char* program :
       {"blackboard_bench", "modeler_bench", "knowledge_sources_bench", "scheduler_bench"}) {
    const std::string out = o.work_dir + "/" + program + ".json";
    const std::string command = o.bench_dir + "/" + program +
                                " --benchmark_repetitions=" + std::to_string(o.repetitions) +
                                " --benchmark_enable_random_interleaving=true"
                                " --benchmark_report_aggregates_only=true --benchmark_out=" +
                                out + " --benchmark_out_format=json > /dev/null 2>&1";
    Result<std::string> ran = Command(command);
    if (!ran.ok()) return ran.status();
    std::ifstream in(out);
    json j = json::parse(in, nullptr, false);
    if (!j.is_object()) return Corrupt(out + ": not Google Benchmark's JSON output");
    outputs[program] = std::move(j);
  }
  Result<std::string> service = Command(o.bench_dir + "/service_bench --repetitions " +
                                        std::to_string(o.repetitions) + " 2>/dev/null");
  if (!service.ok()) return service.status();
  return PerformanceMarkdown(outputs, *service, o.stamp, o.repetitions);
}

}  // namespace aex::evidence
