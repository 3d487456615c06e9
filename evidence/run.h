// One exploration of a simulated scene for the evidence: `aexd explore`'s engine in one process,
// its blackboard kept in a database and opened again afterwards, so that what each step did (the
// camera's images, the laser's scans, the models as they grew) can be shown beside the report.
//
// Not thread-safe: one Run is used by one thread.
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "base/status.h"
#include "blackboard/blackboard.h"

namespace aex::evidence {

// Where the project's files are: the rules, the knowledge-source plugins, the scenes.
struct Paths {
  std::string source_dir;  // the checkout: scenes/ and rules/ under it
  std::string plugin_dir;
  std::string rules_dir() const { return source_dir + "/rules"; }
  std::string scene(const std::string& name) const {
    return source_dir + "/scenes/" + name + ".json";
  }
};

struct RunOptions {
  std::string scene_path;
  std::string order_path;             // a fixed sequence (aex-order/1), or empty: auto
  std::vector<std::string> disabled;  // sensors left out
  std::vector<std::pair<std::string, double>> rule_weights;
  std::string db_path;  // the blackboard's database (replaced); empty: none kept
};

struct Run {
  nlohmann::json report;                               // aex-report/1, with the truth
  std::string summary;                                 // each decision and the stop reason
  std::unique_ptr<blackboard::Blackboard> blackboard;  // the kept database; null without one
};

// Errors: Explore's (a scene, order or rules file that cannot be read), a database that cannot
// be opened again.
Result<Run> RunScene(const Paths& paths, const RunOptions& options);

// A scene file of `scene` (JSON) written to `path`, for scenes made here (the noise sweep's, the
// alignment fixture). Errors: a path that cannot be written.
Status WriteScene(const nlohmann::json& scene, const std::string& path);

}  // namespace aex::evidence
