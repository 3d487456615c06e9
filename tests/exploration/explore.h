// Explores a scene through the engine to its stop, for the exploration tests: the cell, the
// engine (its blackboard and session) and the report compared with the truth.
#pragma once

#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "daemon/sim_cell.h"
#include "exploration/engine.h"
#include "exploration/report.h"
#include "support/temp_dir.h"

namespace aex::testing {

inline const std::string kSource = AEX_SOURCE_DIR;

struct Explored {
  std::unique_ptr<daemon::SimCell> cell;
  std::unique_ptr<exploration::Engine> engine;
  nlohmann::json report;
};

// Explores `scene` (JSON) to its stop; the report compares with the truth.
inline Explored Explore(const nlohmann::json& scene, const aex::testing::TempDir& dir) {
  const std::string path = dir.File("scene.json");
  std::ofstream(path) << scene.dump(1);
  Explored run;
  auto cell = daemon::SimCell::Open(path, kSource + "/rules/sensor_profiles.json");
  EXPECT_TRUE(cell.ok()) << cell.status().ToString();
  if (!cell.ok()) return run;
  run.cell = std::move(*cell);
  exploration::EngineOptions o;
  o.rules_dir = kSource + "/rules";
  o.plugin_dir = AEX_PLUGIN_DIR;
  auto engine = exploration::Engine::Open(run.cell.get(), o);
  EXPECT_TRUE(engine.ok()) << engine.status().ToString();
  if (!engine.ok()) return run;
  run.engine = std::move(*engine);
  for (int i = 0; i < 500; ++i) {
    Result<exploration::StepResult> step = run.engine->Step();
    EXPECT_TRUE(step.ok());
    if (!step.ok() || step->kind == exploration::StepResult::Kind::kStopped) break;
  }
  EXPECT_TRUE(run.engine->Stop("test").ok());
  Result<std::string> report =
      exploration::BuildReport(*run.engine->snapshot(), run.engine->session(), run.cell->truth());
  EXPECT_TRUE(report.ok());
  if (report.ok()) run.report = nlohmann::json::parse(*report);
  return run;
}

inline nlohmann::json Scene(const std::string& name) {
  std::ifstream in(kSource + "/scenes/" + name);
  return nlohmann::json::parse(in);
}

}  // namespace aex::testing
