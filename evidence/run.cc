#include "evidence/run.h"

#include <filesystem>
#include <fstream>

#include "daemon/explore.h"

namespace aex::evidence {

Result<Run> RunScene(const Paths& paths, const RunOptions& options) {
  daemon::ExploreOptions explore;
  explore.scene_path = options.scene_path;
  explore.rules_dir = paths.rules_dir();
  explore.plugin_dir = paths.plugin_dir;
  explore.order_path = options.order_path;
  explore.disabled = options.disabled;
  explore.rule_weights = options.rule_weights;
  explore.db_path = options.db_path;
  if (!options.db_path.empty()) {
    // A kept database would be resumed: each run starts afresh.
    std::error_code ignored;
    std::filesystem::remove(options.db_path, ignored);
  }
  Result<daemon::ExploreResult> explored = daemon::Explore(explore);
  if (!explored.ok()) return explored.status().WithContext(options.scene_path);
  Run run;
  run.report = nlohmann::json::parse(explored->report_json);
  run.summary = explored->summary;
  if (options.db_path.empty()) return run;
  Result<std::unique_ptr<blackboard::Blackboard>> opened =
      daemon::OpenBlackboard(options.db_path, paths.rules_dir(), false);
  if (!opened.ok()) return opened.status().WithContext(options.db_path);
  run.blackboard = std::move(*opened);
  return run;
}

Status WriteScene(const nlohmann::json& scene, const std::string& path) {
  std::ofstream out(path);
  out << scene.dump(1) << "\n";
  if (!out) return IoError(path + ": cannot write the scene file");
  return Status::Ok();
}

}  // namespace aex::evidence
