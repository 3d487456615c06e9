// KnowledgeSource: one exploratory mechanism of the reference (section 3.3) — a sensor and the
// descriptors it needs and produces — and the small versioned C entry point through which a
// plugin (one shared library per modality) hands its knowledge sources to aexd.
//
// A knowledge source sees the blackboard (a snapshot) and its own sensor only. Run() moves the
// arm and reads the sensor through the driver interfaces, and fills an ActionBatch with
// descriptors in the robot frame, the raw observations, and the outcome; a failed run carries
// a reason a person can act on and no descriptors (the blackboard refuses them anyway).
//
// Plugins are built with the same compiler and flags as aexd (they exchange C++ objects
// through the entry point); the API version guards against mixing builds of different
// interfaces. Knowledge sources run on the exploration thread only.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "blackboard/action_batch.h"
#include "blackboard/state.h"
#include "drivers/devices.h"

namespace aex::knowledge_sources {

// What a knowledge source declares (the registry checks it against the rules).
struct Spec {
  std::string name;                   // "vision.localize_objects"
  std::string sensor;                 // "vision", "range", "force", "tactile", "none"
  std::vector<std::string> needs;     // descriptors that must be on the blackboard for a target
  std::vector<std::string> produces;  // descriptors it posts
  // It settles what other actions found (the data integration): offered when their evidence
  // changed, run before anything is chosen (scheduler::Candidate::settles).
  bool settles = false;
};

// The devices a knowledge source may use; it uses only its own sensor (and the arm).
struct Devices {
  drivers::Arm* arm = nullptr;
  drivers::Camera* camera = nullptr;
  drivers::RangeSensor* range = nullptr;
  drivers::TactilePad* tactile = nullptr;
  drivers::ForceTorqueSensor* force = nullptr;
};

class KnowledgeSource {
 public:
  virtual ~KnowledgeSource() = default;
  virtual const Spec& spec() const = 0;
  // The entities it could run on now (0 stands for the cell itself, before a workspace).
  virtual std::vector<blackboard::EntityId> Targets(const blackboard::State& state) const = 0;
  // Runs on `target`; the batch it fills is committed as one action. It reports failures in
  // the batch; should it throw, the engine catches it and the action fails (kCrashed).
  virtual void Run(blackboard::EntityId target, const blackboard::State& state,
                   const Devices& devices, blackboard::ActionBatch* batch) = 0;

  // The error it expects of `descriptor` now, where the cell has measured it (a calibration on
  // the blackboard) or knows it worse than the rules say (a calibration missing or stale): the
  // scheduler rates it by this instead of rules/costs.json's accuracy and says why. Nothing:
  // the rules' figure holds, unremarked.
  struct ExpectedError {
    std::optional<double> error;  // in the descriptor's unit; nothing: costs.json's figure
    std::string why;
  };
  virtual std::optional<ExpectedError> Expected(const blackboard::State& /*state*/,
                                                const std::string& /*descriptor*/) const {
    return std::nullopt;
  }

  // Why it offers `target` now, when the rules alone do not say it (what it was asked to settle:
  // "an object's pose is in doubt: ..."): shown in the rating and kept in the decision log.
  virtual std::string Why(const blackboard::State& /*state*/,
                          blackboard::EntityId /*target*/) const {
    return {};
  }
};

using KnowledgeSourceList = std::vector<std::unique_ptr<KnowledgeSource>>;

// The plugin interface version this build speaks.
inline constexpr int kPluginApiVersion = 3;

}  // namespace aex::knowledge_sources

// Every plugin defines these two functions (AEX_DEFINE_PLUGIN below writes them).
extern "C" {
// The API version the plugin was built against.
int aex_plugin_api_version();
// Appends the plugin's knowledge sources to `out` (a KnowledgeSourceList*); returns 0 on
// success. Called only when the versions match.
int aex_plugin_create(void* out);
}

// aex_plugin_create's code when the plugin's fill function threw: no exception crosses the
// plugin boundary.
namespace aex::knowledge_sources {
inline constexpr int kPluginCreateThrew = 2;
}  // namespace aex::knowledge_sources

// Only the two entry points leave a plugin: the build hides every other symbol (see
// knowledge_sources/CMakeLists.txt), so plugins never clash with aexd or with each other.
#define AEX_PLUGIN_EXPORT extern "C" __attribute__((visibility("default")))

#define AEX_DEFINE_PLUGIN(fill)                                                    \
  AEX_PLUGIN_EXPORT int aex_plugin_api_version() {                                 \
    return ::aex::knowledge_sources::kPluginApiVersion;                            \
  }                                                                                \
  AEX_PLUGIN_EXPORT int aex_plugin_create(void* out) {                             \
    auto* list = static_cast<::aex::knowledge_sources::KnowledgeSourceList*>(out); \
    try {                                                                          \
      fill(list);                                                                  \
    } catch (...) {                                                                \
      list->clear();                                                               \
      return ::aex::knowledge_sources::kPluginCreateThrew;                         \
    }                                                                              \
    return 0;                                                                      \
  }
