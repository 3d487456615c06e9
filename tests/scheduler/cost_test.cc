#include "scheduler/cost.h"

#include <gtest/gtest.h>

#include "support/rules.h"

namespace aex::scheduler {
namespace {

class CostTest : public ::testing::Test {
 protected:
  void SetUp() override {
    Result<Rulebook> r = testing::RulesFiles().Load();
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    rules_ = std::move(r).value();
  }
  // The total, or 0 when impossible (the reference's convention).
  double Cost(const std::string& d, const std::string& s, const CostQuery& q = {}) const {
    auto plan = CostWithDependencies(rules_, d, s, q);
    return plan ? plan->total : 0;
  }
  Rulebook rules_;
};

// Worked by hand from Table 3.5 (costs) and Table 3.4 (dependencies), nothing known yet.
// The cheapest sensor of each dependency: d1 vision 1, d3 vision 3, d4 PLR 2, d7 PLR 3.
TEST_F(CostTest, TableWorkedByHandWithNothingKnown) {
  EXPECT_EQ(Cost("workspace.object_count", "vision"), 1);            // d1 s1: 1
  EXPECT_EQ(Cost("workspace.object_count", "range"), 6);             // d1 s2: 6
  EXPECT_EQ(Cost("workspace.relative_positions", "vision"), 3 + 1);  // d2 s1 + d1
  EXPECT_EQ(Cost("workspace.relative_positions", "range"), 7 + 1);   // d2 s2 + d1 by vision
  EXPECT_EQ(Cost("object.bbox", "range"), 2);
  EXPECT_EQ(Cost("object.surface_type", "range"), 5 + 3 + 2);  // d5 + d3 + d4
  EXPECT_EQ(Cost("object.surface_type", "tactile"), 4 + 3 + 2);
  EXPECT_EQ(Cost("object.compliance", "force"), 2 + 3);  // d6 + d3
  EXPECT_EQ(Cost("surface.plane", "range"), 3 + 3);      // d7 + d3
  EXPECT_EQ(Cost("surface.plane", "force"), 4 + 3);
  EXPECT_EQ(Cost("surface.adjacent", "range"), 6 + 3 + 2 + 3);  // d8 + d3 + d4 + d7
  EXPECT_EQ(Cost("surface.adjacent", "tactile"), 4 + 3 + 2 + 3);
  EXPECT_EQ(Cost("edge.pose", "tactile"), 2 + 3 + 3);        // d9 + d3 + d7
  EXPECT_EQ(Cost("edge.length", "tactile"), 4 + 3 + 3 + 2);  // d10 + d3 + d7 + d9
  // d11 needs d7 and d9; they need d3, which is counted once.
  EXPECT_EQ(Cost("vertex.location", "tactile"), 5 + 3 + 2 + 3);
  // A zero cell is impossible, not free.
  EXPECT_EQ(Cost("vertex.location", "range"), 0);
  EXPECT_EQ(Cost("object.compliance", "vision"), 0);
}

TEST_F(CostTest, KnownDescriptorsCostNothingMore) {
  CostQuery q;
  q.known = {"object.position"};
  EXPECT_EQ(Cost("surface.adjacent", "tactile", q), 4 + 2 + 3);
  q.known = {"object.position", "object.bbox", "surface.plane"};
  EXPECT_EQ(Cost("surface.adjacent", "tactile", q), 4);
  // Knowing d7 stops the recursion: its own dependency d3 is not needed for d11.
  q.known = {"surface.plane"};
  EXPECT_EQ(Cost("vertex.location", "tactile", q), 5 + 2 + 3);  // d11 + d9 + d3 (for d9)
}

TEST_F(CostTest, UnusableSensorsDropOutAndAlternatesRise) {
  CostQuery no_vision;
  no_vision.usable = {"range", "force", "tactile"};
  // d3 now comes from PLR at 7.
  EXPECT_EQ(Cost("surface.adjacent", "tactile", no_vision), 4 + 7 + 2 + 3);
  EXPECT_EQ(Cost("workspace.object_count", "vision", no_vision), 0);
  auto count = CheapestPlan(rules_, "workspace.object_count", no_vision);
  ASSERT_TRUE(count.has_value());
  EXPECT_EQ(count->steps.back().sensor, "range");
  EXPECT_EQ(count->total, 6);

  CostQuery no_range;
  no_range.usable = {"vision", "force", "tactile"};
  // d4 from vision at 6, d7 from force at 4.
  EXPECT_EQ(Cost("surface.adjacent", "tactile", no_range), 4 + 3 + 6 + 4);

  CostQuery touch_only;
  touch_only.usable = {"tactile"};
  // d3 cannot be had by touch alone (Table 3.5), so nothing that needs it is possible.
  EXPECT_EQ(Cost("surface.adjacent", "tactile", touch_only), 0);
  EXPECT_FALSE(CheapestPlan(rules_, "edge.pose", touch_only).has_value());
}

TEST_F(CostTest, PlanListsTheMissingDependenciesFirst) {
  auto plan = CheapestPlan(rules_, "surface.adjacent", {});
  ASSERT_TRUE(plan.has_value());
  EXPECT_EQ(plan->total, 12);
  std::vector<std::string> order;
  for (const PlanStep& s : plan->steps) order.push_back(s.descriptor + "/" + s.sensor);
  EXPECT_EQ(order, (std::vector<std::string>{"object.position/vision", "object.bbox/range",
                                             "surface.plane/range", "surface.adjacent/tactile"}));
}

TEST_F(CostTest, TheReferenceMatrixProductCountsImpossibleDependenciesAsFree) {
  // Eq. 3.7 for d8 with tactile: C(d3,s4) + C(d4,s4) + C(d7,s4) + C(d8,s4) = 0 + 0 + 0 + 4.
  EXPECT_EQ(ReferenceMatrixProductCost(rules_, "surface.adjacent", "tactile"), 4);
  // Ours prices the dependencies by the sensors that can extract them.
  EXPECT_EQ(Cost("surface.adjacent", "tactile"), 12);
  // With PLR both agree that every dependency is PLR's own... except d3, cheaper by vision.
  EXPECT_EQ(ReferenceMatrixProductCost(rules_, "surface.adjacent", "range"), 6 + 7 + 2 + 3);
  EXPECT_EQ(Cost("surface.adjacent", "range"), 6 + 3 + 2 + 3);
}

}  // namespace
}  // namespace aex::scheduler
