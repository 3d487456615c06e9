#include "daemon/explore.h"

#include "daemon/sim_cell.h"
#include "exploration/engine.h"
#include "exploration/order.h"
#include "exploration/report.h"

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
  return result;
}

}  // namespace aex::daemon
