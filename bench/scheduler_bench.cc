// Rating and choosing from an agenda of 10, 100 and 1,000 activations over a blackboard of 50
// objects (each with a position, a box and two surfaces), next to the robot motion a decision
// precedes (the simulated arm's 0.5 s settle alone); the aim is under 1 ms for 100.
#include <benchmark/benchmark.h>

#include <cstdio>

#include "base/heap.h"
#include "blackboard/blackboard.h"
#include "recording_reporter.h"
#include "scheduler/controller.h"

namespace {

using namespace aex;
using namespace aex::blackboard;

struct World {
  World() {
    rules = *rules::Rulebook::LoadDirectory(std::string(AEX_SOURCE_DIR) + "/rules");
    policy =
        *rules::LoadSchedulingPolicy(std::string(AEX_SOURCE_DIR) + "/rules/scheduling.json", rules);
    BlackboardOptions options;
    (void)rules.RegisterDescriptors(&options.registry);
    bb = Blackboard::OpenInMemory(std::move(options));
    const SessionId session = *bb->StartSession("bench");
    ActionId a = *bb->BeginAction({session, "setup", "none", 0});
    ActionBatch batch;
    EntityRef w = batch.NewEntity(EntityKind::kWorkspace, {}, "cell");
    batch.PostDescriptor(w, "workspace.object_count", int64_t{50});
    for (int i = 0; i < 50; ++i) {
      EntityRef o = batch.NewEntity(EntityKind::kObject, w, "o" + std::to_string(i));
      batch.PostDescriptor(o, "object.position", geometry::Vec3(0.01 * i, 0.1, 0.02));
      batch.PostDescriptor(o, "object.bbox",
                           geometry::Box3(geometry::Vec3(0.01 * i, 0.1, 0),
                                          geometry::Vec3(0.01 * i + 0.01, 0.11, 0.02)));
      for (int s = 0; s < 2; ++s) batch.NewEntity(EntityKind::kSurface, o, "s" + std::to_string(s));
    }
    const auto receipt = *bb->Commit(a, std::move(batch));
    for (EntityId e : receipt.entities) {
      const Entity* entity = bb->snapshot()->entity(e);
      (entity->kind == EntityKind::kObject    ? objects
       : entity->kind == EntityKind::kSurface ? surfaces
                                              : others)
          .push_back(e);
    }
  }
  // n activations cycling over knowledge sources and the 50 objects and 100 surfaces.
  std::vector<scheduler::Candidate> Candidates(int n) const {
    const std::vector<scheduler::Candidate> kinds = {
        {"range.surface_type", "range", 0, {"object.surface_type"}},
        {"tactile.surface_type", "tactile", 0, {"object.surface_type"}},
        {"range.surface_count",
         "range",
         0,
         {"object.surface_count", "object.bbox", "surface.points"}},
        {"force.compliance", "force", 0, {"object.compliance"}},
        {"range.surface_normal", "range", 1, {"surface.plane"}},
        {"tactile.trace_edges", "tactile", 1, {"surface.adjacent", "edge.pose"}}};
    std::vector<scheduler::Candidate> out;
    for (int i = 0; i < n; ++i) {
      scheduler::Candidate c = kinds[i % kinds.size()];
      c.target = c.target == 0 ? objects[(i / kinds.size()) % objects.size()]
                               : surfaces[(i / kinds.size()) % surfaces.size()];
      out.push_back(c);
    }
    return out;
  }
  rules::Rulebook rules;
  rules::SchedulingPolicy policy;
  std::unique_ptr<Blackboard> bb;
  std::vector<EntityId> objects, surfaces, others;
};

void BM_Decide(benchmark::State& state) {
  static World world;
  const auto candidates = world.Candidates(static_cast<int>(state.range(0)));
  const Snapshot snap = world.bb->snapshot();
  scheduler::Controller controller(&world.rules, world.policy);
  for (auto _ : state) {
    scheduler::Choice c = controller.Decide(*snap, candidates);
    benchmark::DoNotOptimize(c.run);
  }
}

BENCHMARK(BM_Decide)->Arg(10)->Arg(100)->Arg(1000)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  aex::KeepHeap();  // as aexd runs
  return aex::bench::RunAndSummarize(argc, argv, [](const aex::bench::RecordingReporter& r) {
    const double settle_ms = 500.0;
    for (const char* n : {"BM_Decide/10", "BM_Decide/100", "BM_Decide/1000"}) {
      const double t = r.Time(n);
      std::printf("%s: %.3f ms per decision (with its explanation), %.5f of a 0.5 s arm settle\n",
                  n, t, t / settle_ms);
    }
  });
}
