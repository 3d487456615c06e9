#include "daemon/explore.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "blackboard/blackboard.h"
#include "daemon/sim_cell.h"
#include "exploration/engine.h"
#include "exploration/order.h"
#include "exploration/report.h"
#include "knowledge_sources/force/probe.h"
#include "rules/rulebook.h"

namespace aex::daemon {

Result<ExploreResult> Explore(const ExploreOptions& options) {
  const std::optional<scheduler::Mode> mode = scheduler::ParseMode(options.mode);
  if (!mode)
    return InvalidArgument("unknown mode '" + options.mode + "'; expected auto, operator or step");
  std::optional<exploration::OrderReplayer> replayer;
  if (!options.order_path.empty()) {
    Result<exploration::Order> order = exploration::LoadOrder(options.order_path);
    if (!order.ok()) return order.status();
    replayer.emplace(std::move(*order));
  } else if (*mode != scheduler::Mode::kAuto) {
    return InvalidArgument("mode '" + options.mode +
                           "' waits for an operator; a one-shot exploration needs --order "
                           "(or use mode auto)");
  }
  Result<std::unique_ptr<SimCell>> cell =
      SimCell::Open(options.scene_path, options.rules_dir + "/sensor_profiles.json");
  if (!cell.ok()) return cell.status();

  exploration::EngineOptions engine_options;
  if (!options.force_calibration_path.empty()) {
    Result<std::string> c = ReadForceCalibration(options.force_calibration_path);
    if (!c.ok()) return c.status();
    engine_options.force_calibration_json = *c;
  }
  engine_options.rules_dir = options.rules_dir;
  engine_options.plugin_dir = options.plugin_dir;
  engine_options.db_path = options.db_path;
  engine_options.mode = replayer ? scheduler::Mode::kOperator : scheduler::Mode::kAuto;
  for (const std::string& s : options.disabled)
    engine_options.disabled.push_back({s, "disabled on the command line"});
  Result<std::unique_ptr<exploration::Engine>> opened =
      exploration::Engine::Open(cell->get(), engine_options);
  if (!opened.ok()) return opened.status();
  exploration::Engine& engine = **opened;
  if (replayer) AEX_RETURN_IF_ERROR(replayer->Check(engine));
  for (const auto& [rule, weight] : options.rule_weights) {
    AEX_RETURN_IF_ERROR(
        engine.controller().SetRuleWeight(rule, weight, "aexd", "asked on the command line"));
  }

  // Asks the hook in; a reload it requests is made here (a rules file with a mistake is
  // refused with why, and the rules in force stay).
  const auto intervene = [&](const scheduler::Activation* chosen) {
    if (!options.intervene) return;
    Intervention in;
    in.controller = &engine.controller();
    in.arm = engine.cell().devices().arm;
    in.actions = engine.controller().actions();
    in.chosen = chosen;
    options.intervene(in);
    if (in.reload) (void)engine.ReloadRules("operator");
  };
  engine.set_before_run([&](const scheduler::Activation& a) { intervene(&a); });

  std::string stop;
  while (stop.empty()) {
    // What the last step found is integrated before anyone looks at the agenda again.
    if (Result<int> settled = engine.Settle(); !settled.ok()) return settled.status();
    intervene(nullptr);
    if (replayer && !engine.controller().choice_pending() && !engine.controller().aborted() &&
        !replayer->ChooseNext(engine)) {
      stop = "the fixed order is done";
      break;
    }
    Result<exploration::StepResult> step = engine.Step();
    if (!step.ok()) return step.status();
    if (step->kind == exploration::StepResult::Kind::kStopped) stop = step->stop_reason;
    if (step->kind == exploration::StepResult::Kind::kWaiting)
      stop = "waiting for an operator, and none is connected";
  }
  AEX_RETURN_IF_ERROR(engine.Stop(stop, replayer ? "order" : "auto"));

  Result<std::string> report =
      exploration::BuildReport(*engine.snapshot(), engine.session(), (*cell)->truth());
  if (!report.ok()) return report.status();
  ExploreResult result;
  result.report_json = std::move(*report);
  for (const std::string& line : engine.log()) result.summary += line + "\n";
  const blackboard::Snapshot end = engine.snapshot();
  if (const blackboard::Descriptor* d =
          knowledge_sources::force::ReadCalibration(*end, knowledge_sources::force::NowS())
              .descriptor)
    result.force_calibration_json = std::get<blackboard::JsonText>(d->value).text;
  return result;
}

Result<std::unique_ptr<blackboard::Blackboard>> OpenBlackboard(const std::string& db,
                                                               const std::string& rules_dir,
                                                               bool create) {
  Result<rules::Rulebook> rules = rules::Rulebook::LoadDirectory(rules_dir);
  if (!rules.ok()) return rules.status();
  blackboard::BlackboardOptions options;
  AEX_RETURN_IF_ERROR(rules->RegisterDescriptors(&options.registry));
  blackboard::SqliteOptions sqlite;
  sqlite.create_if_missing = create;
  return blackboard::Blackboard::OpenFile(db, std::move(options), sqlite);
}

Result<std::string> ReadForceCalibration(const std::string& path) {
  std::ifstream in(path);
  if (!in) return NotFound("cannot read the force calibration file '" + path + "'");
  std::stringstream text;
  text << in.rdbuf();
  const nlohmann::json j = nlohmann::json::parse(text.str(), nullptr, false);
  Result<knowledge_sources::force::ForceCalibration> c =
      knowledge_sources::force::CalibrationFromJson(j);
  if (!c.ok()) {
    return InvalidArgument(path + ": " +
                           (j.is_discarded() ? std::string("not JSON") : c.status().message()));
  }
  return j.dump();
}

Result<ExploreResult> CalibrateForce(ExploreOptions options) {
  options.rule_weights.push_back({"calibrate-on-request", 1.0});
  Result<ExploreResult> r = Explore(options);
  if (!r.ok()) return r;
  const nlohmann::json report = nlohmann::json::parse(r->report_json);
  const nlohmann::json& c = report["force_calibration"];
  if (c.value("state", "") != "calibrated") {
    // Why: the last line of the log about the calibration, or that it was never offered.
    std::string why = "force.calibration never ran (it needs ten rigid faces the laser verified)";
    const size_t at = r->summary.rfind("force.calibration");
    if (at != std::string::npos) {
      const size_t begin = r->summary.rfind('\n', at);
      const size_t from = begin == std::string::npos ? 0 : begin + 1;
      why = r->summary.substr(from, r->summary.find('\n', at) - from);
    }
    return FailedPrecondition("no force calibration was made: " + why);
  }
  return r;
}

std::string CalibrationTable(const std::string& report_json) {
  const nlohmann::json report = nlohmann::json::parse(report_json);
  const nlohmann::json& c = report["force_calibration"];
  std::string out;
  char line[256];
  const nlohmann::json& s = c["scale"];
  std::snprintf(line, sizeof line,
                "force calibration %s (%s): scale factors x %.4f y %.4f z %.4f (relative to z), "
                "friction %.3f, residual %.2f deg rms (worst %.2f) over %d pushes on %d faces\n",
                c.value("date", "").c_str(), c.value("state", "").c_str(), s[0].get<double>(),
                s[1].get<double>(), s[2].get<double>(), c.value("friction_mu", 0.0),
                c.value("residual_deg", 0.0), c.value("worst_deg", 0.0), c.value("samples", 0),
                c.value("training_faces", 0));
  out += line;
  if (c.contains("truth")) {
    const nlohmann::json& t = c["truth"];
    std::snprintf(line, sizeof line, "truth: scale factors x %.4f y %.4f z 1, friction %.3f\n",
                  t["scale"][0].get<double>(), t["scale"][1].get<double>(),
                  t.value("friction_mu", 0.0));
    out += line;
  }
  out +=
      "Table 4.3: theta (azimuth) and phi (from the vertical) of each test face's normal, deg\n"
      "  force theta  phi | position theta  phi | truth theta  phi | error force  position\n";
  for (const nlohmann::json& row : c["test"]) {
    const nlohmann::json truth = row.value("truth", nlohmann::json::object());
    std::snprintf(line, sizeof line,
                  "        %6.1f %5.1f |          %6.1f %5.1f |       %6.1f %5.1f |       %5.2f "
                  "    %5.2f\n",
                  row["force"]["theta_deg"].get<double>(), row["force"]["phi_deg"].get<double>(),
                  row["position"]["theta_deg"].get<double>(),
                  row["position"]["phi_deg"].get<double>(), truth.value("theta_deg", NAN),
                  truth.value("phi_deg", NAN), row.value("force_error_deg", NAN),
                  row.value("position_error_deg", NAN));
    out += line;
  }
  return out;
}

}  // namespace aex::daemon
