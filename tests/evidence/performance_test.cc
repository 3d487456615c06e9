// docs/performance.md from the benchmarks' outputs: medians picked, ratios against the
// baselines, aims judged; a benchmark missing is an error that names it.
#include "evidence/performance.h"

#include <gtest/gtest.h>

namespace aex::evidence {
namespace {

using nlohmann::json;

// An aggregate as Google Benchmark writes it (the mean too, to be passed over).
void Add(json* out, const std::string& name, double real_time, const std::string& unit,
         double per_s = 0, const json& counters = json::object()) {
  for (const char* aggregate : {"mean", "median"}) {
    json b = {{"run_name", name},
              {"run_type", "aggregate"},
              {"aggregate_name", aggregate},
              {"real_time", aggregate == std::string("mean") ? 1e9 : real_time},
              {"time_unit", unit}};
    if (per_s > 0) b["items_per_second"] = aggregate == std::string("mean") ? 1.0 : per_s;
    for (const auto& [counter, value] : counters.items())
      b[counter] = aggregate == std::string("mean") ? json(-1.0) : value;
    (*out)["benchmarks"].push_back(b);
  }
}

std::map<std::string, json> Outputs() {
  std::map<std::string, json> o;
  for (int n : {1, 10, 1000}) {
    const std::string arg = "/" + std::to_string(n) + "/real_time";
    const double ratio = n == 1 ? 0.5 : 0.9;
    Add(&o["blackboard_bench"], "BM_BlackboardAgainstPlain" + arg, 1, "ns", 0,
        {{"plain_per_s", 1000 * n}, {"blackboard_per_s", 1100 * n * ratio}, {"ratio", ratio}});
    Add(&o["blackboard_bench"], "BM_BlackboardCommit" + arg, 1, "ns", 1000 * n);
    Add(&o["blackboard_bench"], "BM_BlackboardCommitWhileReading" + arg, 1, "ns", 850 * n);
  }
  for (int n : {10, 100, 1000, 10000}) {
    Add(&o["modeler_bench"], "BM_Qhull/" + std::to_string(n), 100.0 * n, "us");
    const double ratio = n <= 100 ? 0.8 : 2.5;
    Add(&o["modeler_bench"], "BM_ClippingAgainstQhull/" + std::to_string(n), 1, "us", 0,
        {{"qhull_us", 110.0 * n}, {"clipping_us", 110.0 * n * ratio}, {"ratio", ratio}});
  }
  Add(&o["modeler_bench"], "BM_TripleIntersection/10", 5000, "us");
  Add(&o["knowledge_sources_bench"], "BM_DynamicThresholdAgainstOtsu", 4.0, "ms", 0,
      {{"ours_ms", 3.0}, {"otsu_ms", 1.0}, {"ratio", 3.0}});
  for (int n : {10, 100, 1000})
    Add(&o["scheduler_bench"], "BM_Decide/" + std::to_string(n), 0.01 * n, "ms");
  return o;
}

TEST(PerformanceTest, RatiosOfTheMediansAgainstTheBaselinesWithTheirAims) {
  Result<std::string> md = PerformanceMarkdown(Outputs(), "status 0.93x\n", "today", 5);
  ASSERT_TRUE(md.ok()) << md.status().ToString();
  // The store: the median of the ratios in turn judged (0.5 at one descriptor an action, below
  // 0.8; 0.9 above), not the ratio of the median rates (0.55 and 0.99); with a reader, 850 of the
  // blackboard's 1000 alone.
  EXPECT_NE(md->find("| 1 | 1000 | 550 | 0.50 | 1000 | 850 | 0.85 | **not met** |"),
            std::string::npos)
      << *md;
  EXPECT_NE(md->find("| 10 | 10000 | 9900 | 0.90 | 10000 | 8500 | 0.85 | met |"),
            std::string::npos);
  // The modeler: 0.8 of Qhull in turn up to 100 (met), 2.5 at 1,000 (not), none asked at
  // 10,000; the triple intersection against Qhull's own runs (5000 / 1000 us).
  EXPECT_NE(md->find("| 100 | 11000.0 | 8800.0 | 0.80 | — | — | met |"), std::string::npos);
  EXPECT_NE(md->find("| 1000 | 110000.0 | 275000.0 | 2.50 | — | — | **not met** |"),
            std::string::npos);
  EXPECT_NE(md->find("| 10 | 1100.0 | 880.0 | 0.80 | 5000.0 | 5.00 | met |"), std::string::npos);
  // Vision at 3x Otsu, the aim 2x.
  EXPECT_NE(md->find("| 3.000 | 1.000 | 3.00 | **not met** |"), std::string::npos);
  // A decision among 100 activations in 1 ms: 0.2 % of a settle, the aim (under 1 ms) not met.
  EXPECT_NE(md->find("| 100 | 1.000 | 0.200 % | **not met** |"), std::string::npos);
  EXPECT_NE(md->find("status 0.93x"), std::string::npos);
  EXPECT_NE(md->find("median of 5 repetitions"), std::string::npos);
}

TEST(PerformanceTest, ABenchmarkMissingIsAnErrorThatNamesIt) {
  std::map<std::string, json> o = Outputs();
  o["knowledge_sources_bench"]["benchmarks"] = json::array();
  Result<std::string> md = PerformanceMarkdown(o, "", "today", 5);
  ASSERT_FALSE(md.ok());
  EXPECT_NE(md.status().message().find("BM_DynamicThresholdAgainstOtsu"), std::string::npos);
  o.erase("modeler_bench");
  EXPECT_NE(PerformanceMarkdown(o, "", "today", 5).status().message().find("modeler_bench"),
            std::string::npos);
}

}  // namespace
}  // namespace aex::evidence
