// aexd: the aex daemon. For now, one-shot commands: `aexd explore` explores a simulated scene
// to a stop and writes the report; `aexd demo` writes a hand-made workspace into a blackboard
// and prints it; `aexd show` prints a blackboard; `aexd rules` checks the rules and prints
// Table 3.5 with each descriptor's cost including its dependencies; `aexd plugins` lists the
// knowledge sources; `aexd sim render` writes what each simulated sensor sees.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "base/heap.h"
#include "blackboard/blackboard.h"
#include "daemon/config.h"
#include "daemon/demo.h"
#include "daemon/explore.h"
#include "daemon/print.h"
#include "daemon/serve.h"
#include "daemon/sim_cell.h"
#include "daemon/sim_random.h"
#include "daemon/sim_render.h"
#include "drivers/devices.h"
#include "exploration/report.h"
#include "knowledge_sources/plugin_loader.h"
#include "rules/rulebook.h"
#include "rules/scheduling_policy.h"
#include "scheduler/controller.h"
#include "scheduler/cost.h"

namespace {

using namespace aex;

int Fail(const Status& status) {
  std::cerr << "aexd: " << status.ToString() << "\n";
  return 1;
}

int WriteReport(const std::string& path, const std::string& text) {
  if (path == "-") {
    std::cout << text << "\n";
    return 0;
  }
  std::ofstream out(path);
  out << text << "\n";
  if (!out) return Fail(Unavailable(path + ": cannot write the report"));
  std::cerr << "report written to " << path << "\n";
  return 0;
}

int PrintRules(const std::string& rules_dir) {
  Result<rules::Rulebook> rules = rules::Rulebook::LoadDirectory(rules_dir);
  if (!rules.ok()) return Fail(rules.status());
  // The scheduling rules and the sensor profiles are checked too.
  Result<rules::SchedulingPolicy> policy =
      rules::LoadSchedulingPolicy(rules_dir + "/scheduling.json", *rules);
  if (!policy.ok()) return Fail(policy.status());
  Result<drivers::sim::ProfileKeys> profiles =
      drivers::sim::LoadProfileKeys(rules_dir + "/sensor_profiles.json");
  if (!profiles.ok()) return Fail(profiles.status());
  std::printf("%-30s", "descriptor (cost with deps)");
  for (const auto& s : rules->sensors()) std::printf("%10s", s.name.c_str());
  std::printf("\n");
  for (const auto& d : rules->descriptors()) {
    std::printf("%-30s", d.name.c_str());
    for (const auto& s : rules->sensors()) {
      const auto plan = scheduler::CostWithDependencies(*rules, d.name, s.name, {});
      if (plan)
        std::printf("%10g", plan->total);
      else
        std::printf("%10s", "-");
    }
    std::printf("\n");
  }
  return 0;
}

// What a signal asked of a running exploration: SIGHUP reloads the scheduling rules, SIGINT
// and SIGTERM abort it (the arm stops at once; the report of what was done is still written).
std::atomic<bool> g_reload{false}, g_abort{false};
std::atomic<drivers::Arm*> g_arm{nullptr};

extern "C" void OnSignal(int signal) {
  if (signal == SIGHUP) {
    g_reload.store(true);
    return;
  }
  drivers::Arm* arm = g_arm.load();
  if (arm == nullptr) {
    // Still loading the scene, the rules or the database: nothing to save, so stop now.
    static const char kMessage[] = "aexd: stopped by a signal before the exploration began\n";
    (void)!::write(STDERR_FILENO, kMessage, sizeof kMessage - 1);
    ::_exit(128 + signal);
  }
  g_abort.store(true);
  arm->Stop();
}

void InterveneFromSignals(daemon::Intervention& in) {
  g_arm.store(in.arm);
  if (g_reload.exchange(false)) in.reload = true;
  if (g_abort.load() && !in.controller->aborted()) {
    in.controller->Abort("signal", "the process was asked to stop");
    in.arm->Stop();
  }
}

// A one-shot exploration's directories, and the signals that reach it: SIGHUP reloads the
// scheduling rules, SIGINT and SIGTERM abort it (its report is still written).
void OneShot(const std::string& rules_dir, const std::string& plugin_dir,
             daemon::ExploreOptions* options) {
  options->rules_dir = rules_dir;
  options->plugin_dir = plugin_dir;
  options->intervene = InterveneFromSignals;
  std::signal(SIGHUP, OnSignal);
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
}

}  // namespace

int main(int argc, char** argv) {
  aex::KeepHeap();
  CLI::App app{"aexd: active exploration of a robot workcell by sight and touch"};
  app.require_subcommand(1);
  std::string rules_dir = AEX_DEFAULT_RULES_DIR;
  app.add_option("--rules", rules_dir, "directory of the rules files")->capture_default_str();
  app.fallthrough();  // --rules may come after the subcommand too

  std::string db;
  bool replace = false;
  auto* demo =
      app.add_subcommand("demo", "write a hand-made workspace into a blackboard and print it");
  demo->add_option("--db", db, "blackboard database file")->required();
  demo->add_flag("--replace", replace, "delete an existing database at that path first");

  auto* show = app.add_subcommand("show", "print what a blackboard holds");
  show->add_option("--db", db, "blackboard database file")->required();

  app.add_subcommand("rules",
                     "check the rules and print the cost of each descriptor with its "
                     "dependencies, per sensor");

  std::string plugin_dir = AEX_DEFAULT_PLUGIN_DIR;
  auto* plugins = app.add_subcommand("plugins", "load the knowledge-source plugins and list them");
  plugins->add_option("--plugins", plugin_dir, "plugin directory")->capture_default_str();

  auto* sim = app.add_subcommand("sim", "the simulated workcell");
  sim->require_subcommand(1);
  std::string scene_path, out_dir;
  int grid = 100;
  auto* render =
      sim->add_subcommand("render", "write what each sensor sees of a scene as PNG files");
  render->add_option("--scene", scene_path, "scene file (docs/scene-format.md)")->required();
  render->add_option("--out", out_dir, "directory for camera.png, range.png, tactile.png")
      ->required();
  render->add_option("--grid", grid, "range grid size (grid x grid readings)")
      ->capture_default_str();

  drivers::sim::RandomSceneOptions random_options;
  std::string random_kind = "mixed", random_out;
  auto* random = sim->add_subcommand(
      "random", "write a generated scene (docs/scene-format.md) and what of it can be reached");
  random->add_option("--seed", random_options.seed, "the same seed gives the same scene")
      ->capture_default_str();
  random->add_option("--kind", random_kind, "convex, concave or mixed")
      ->capture_default_str()
      ->check(CLI::IsMember({"convex", "concave", "mixed"}));
  random->add_option("--objects", random_options.objects, "1 to 4 (default: as the seed says)")
      ->check(CLI::Range(1, 4));
  random->add_option("--out", random_out, "the scene file, or - for standard output")->required();

  daemon::ExploreOptions explore_options;
  std::string report_path;
  auto* explore =
      app.add_subcommand("explore",
                         "explore a simulated scene to the end in one process and write "
                         "the report (docs/report-format.md)");
  explore->add_option("--scene", explore_options.scene_path, "scene file (docs/scene-format.md)")
      ->required();
  explore->add_option("--report", report_path, "report file, or - for standard output")->required();
  explore->add_option("--mode", explore_options.mode, "auto (or operator/step, with --order)")
      ->capture_default_str();
  explore->add_option(
      "--order", explore_options.order_path,
      "a fixed sequence of steps to replay (aex-order/1: knowledge source and targets each/first)");
  explore->add_option("--disable", explore_options.disabled,
                      "sensors not to use (vision, range, force, tactile)");
  explore->add_option("--force-calibration", explore_options.force_calibration_path,
                      "the wrist's calibration file (aexd calibrate force --out)");
  explore->add_option("--db", explore_options.db_path,
                      "keep the blackboard in this database (default: in memory)");
  explore->add_option("--plugins", plugin_dir, "plugin directory")->capture_default_str();
  daemon::ExploreOptions calibrate_options;
  calibrate_options.scene_path = "scenes/calibration-force.json";
  std::string calibrate_sensor, calibrate_report;
  auto* calibrate = app.add_subcommand(
      "calibrate",
      "calibrate a sensor on a simulated fixture: 'force' explores the fixture, pushes the tool "
      "onto ten faces the laser verified, keeps the wrist's scale factors and friction on the "
      "blackboard and prints the reference's Table 4.3 for ten more");
  calibrate->add_option("sensor", calibrate_sensor, "the sensor to calibrate: force")
      ->required()
      ->check(CLI::IsMember({"force"}));
  calibrate->add_option("--scene", calibrate_options.scene_path, "the fixture's scene file")
      ->capture_default_str();
  calibrate->add_option("--db", calibrate_options.db_path,
                        "keep the blackboard (and the calibration) in this database");
  calibrate->add_option("--report", calibrate_report, "also write the report here (- for stdout)");
  std::string calibrate_out;
  calibrate->add_option("--out", calibrate_out,
                        "write the calibration file here, for explorations of other cells "
                        "(aexd explore --force-calibration)");
  calibrate->add_option("--plugins", plugin_dir, "plugin directory")->capture_default_str();
  std::string report_db, report_scene, report_out = "-";
  auto* report =
      app.add_subcommand("report",
                         "rebuild the report (docs/report-format.md) of the newest session from a "
                         "blackboard database");
  report->add_option("--db", report_db, "blackboard database file")->required();
  report->add_option("--scene", report_scene,
                     "the simulated scene explored, to compare with its truth");
  report->add_option("--report", report_out, "report file, or - for standard output")
      ->capture_default_str();
  std::string config_path, listen, state_dir, serve_scene;
  auto* serve = app.add_subcommand(
      "serve", "run as a service: the JSON-RPC protocol of docs/protocol.md on TCP");
  serve->add_option("--config", config_path, "configuration file (aex-config/1)");
  serve->add_option("--listen", listen, "HOST:PORT to listen on (default 127.0.0.1:7707)");
  serve->add_option("--state-dir", state_dir,
                    "the blackboard database, the token and exported files");
  serve->add_option("--scene", serve_scene, "the simulated workcell's scene file");
  serve->add_option("--plugins", plugin_dir, "plugin directory")->capture_default_str();
  std::string check_path;
  auto* check =
      app.add_subcommand("check-config", "check a configuration file and print what it sets");
  check->add_option("file", check_path, "configuration file")->required();
  CLI11_PARSE(app, argc, argv);

  if (app.got_subcommand("check-config")) {
    daemon::ServiceConfig config;
    config.rules_dir = rules_dir;
    config.plugin_dir = plugin_dir;
    if (Status s = daemon::LoadConfig(check_path, &config); !s.ok()) return Fail(s);
    std::cout << check_path << ": ok\n  listen " << config.listen_host << ":" << config.listen_port
              << "\n  state_dir " << (config.state_dir.empty() ? "(not set)" : config.state_dir)
              << "\n  scene " << (config.scene_path.empty() ? "(not set)" : config.scene_path)
              << "\n  token "
              << (config.token.empty() ? "generated into the state directory" : "configured")
              << "\n";
    if (Status s = daemon::CheckConfig(config); !s.ok()) {
      std::cout << "  but it cannot start as it is: " << s.message() << "\n";
    }
    return 0;
  }
  if (app.got_subcommand("serve")) {
    daemon::ServiceConfig config;
    config.rules_dir = rules_dir;
    config.plugin_dir = plugin_dir;
    if (!config_path.empty()) {
      if (Status s = daemon::LoadConfig(config_path, &config); !s.ok()) return Fail(s);
    }
    if (!listen.empty()) {
      if (Status s = daemon::ParseListen(listen, &config.listen_host, &config.listen_port); !s.ok())
        return Fail(s);
    }
    if (!state_dir.empty()) config.state_dir = state_dir;
    if (!serve_scene.empty()) config.scene_path = serve_scene;
    return daemon::Serve(config);
  }

  if (app.got_subcommand("report")) {
    Result<std::unique_ptr<blackboard::Blackboard>> bb =
        aex::daemon::OpenBlackboard(report_db, rules_dir, false);
    if (!bb.ok()) return Fail(bb.status());
    std::unique_ptr<daemon::SimCell> cell;
    if (!report_scene.empty()) {
      Result<std::unique_ptr<daemon::SimCell>> c =
          daemon::SimCell::Open(report_scene, rules_dir + "/sensor_profiles.json");
      if (!c.ok()) return Fail(c.status());
      cell = std::move(*c);
    }
    Result<std::string> text =
        exploration::BuildReport(*(*bb)->snapshot(), 0, cell ? cell->truth() : nullptr);
    if (!text.ok()) return Fail(text.status());
    return WriteReport(report_out, *text);
  }

  if (app.got_subcommand("explore")) {
    OneShot(rules_dir, plugin_dir, &explore_options);
    Result<daemon::ExploreResult> r = daemon::Explore(explore_options);
    if (!r.ok()) return Fail(r.status());
    std::cerr << r->summary;
    return WriteReport(report_path, r->report_json);
  }

  if (app.got_subcommand("calibrate")) {
    OneShot(rules_dir, plugin_dir, &calibrate_options);
    Result<daemon::ExploreResult> r = daemon::CalibrateForce(calibrate_options);
    if (!r.ok()) return Fail(r.status());
    std::cout << daemon::CalibrationTable(r->report_json);
    if (!calibrate_out.empty()) {
      std::ofstream out(calibrate_out);
      out << r->force_calibration_json << "\n";
      if (!out)
        return Fail(InvalidArgument("cannot write the calibration file '" + calibrate_out + "'"));
    }
    if (!calibrate_report.empty()) return WriteReport(calibrate_report, r->report_json);
    return 0;
  }

  if (app.got_subcommand("rules")) return PrintRules(rules_dir);
  if (app.got_subcommand("plugins")) {
    Result<rules::Rulebook> rules = rules::Rulebook::LoadDirectory(rules_dir);
    if (!rules.ok()) return Fail(rules.status());
    knowledge_sources::PluginRegistry registry;
    for (const std::string& refusal : registry.LoadDirectory(plugin_dir, *rules)) {
      std::cerr << "aexd: " << refusal << "\n";
    }
    for (const auto& ks : registry.knowledge_sources()) {
      const auto& spec = ks->spec();
      std::cout << spec.name << " (" << spec.sensor << "): needs";
      for (const auto& d : spec.needs) std::cout << " " << d;
      if (spec.needs.empty()) std::cout << " nothing";
      std::cout << "; produces";
      for (const auto& d : spec.produces) std::cout << " " << d;
      std::cout << "\n";
    }
    std::cout << registry.plugins().size() << " plugins, " << registry.knowledge_sources().size()
              << " knowledge sources loaded from " << plugin_dir << "\n";
    return 0;
  }
  if (random->parsed()) {
    random_options.kind = *drivers::sim::ParseRandomKind(random_kind);
    Result<std::string> r = daemon::WriteRandomScene(random_options, random_out, rules_dir);
    if (!r.ok()) return Fail(r.status());
    (random_out == "-" ? std::cerr : std::cout) << *r;
    return 0;
  }
  if (app.got_subcommand("sim")) {
    Result<daemon::RenderSummary> r = daemon::RenderScene(scene_path, out_dir, rules_dir, grid);
    if (!r.ok()) return Fail(r.status());
    std::cout << r->text;
    return 0;
  }

  if (app.got_subcommand("demo")) {
    if (replace) {
      for (const char* suffix : {"", "-wal", "-shm", "-aexlock"}) {
        std::error_code ec;
        std::filesystem::remove(db + suffix, ec);
      }
    }
    Result<std::unique_ptr<blackboard::Blackboard>> bb =
        aex::daemon::OpenBlackboard(db, rules_dir, true);
    if (!bb.ok()) return Fail(bb.status());
    if ((*bb)->snapshot()->entity_count() > 0) {
      return Fail(FailedPrecondition(db + " already holds a blackboard; pass --replace to start "
                                          "over, or use `aexd show`"));
    }
    Status st = daemon::WriteDemoWorkspace(**bb);
    if (!st.ok()) return Fail(st);
    std::cout << daemon::DescribeBlackboard(*(*bb)->snapshot());
    std::cout << "\nstored in " << db << "; look inside with\n  sqlite3 " << db
              << " 'select * from current_descriptors'\n";
    return 0;
  }

  Result<std::unique_ptr<blackboard::Blackboard>> bb =
      aex::daemon::OpenBlackboard(db, rules_dir, false);
  if (!bb.ok()) return Fail(bb.status());
  std::cout << daemon::DescribeBlackboard(*(*bb)->snapshot());
  for (blackboard::ActionId id : (*bb)->interrupted_at_open()) {
    std::cout << "action " << id
              << " was running when the last process ended: marked interrupted\n";
  }
  return 0;
}
