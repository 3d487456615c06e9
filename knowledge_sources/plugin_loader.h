// Loading knowledge-source plugins from a directory: every lib*.so there is opened; one that is
// not a plugin, is broken, or speaks another API version is refused with a message and the
// others go on. The registry then checks each knowledge source against the rules (its sensor
// and descriptors must exist, what it needs must be what the rules' dependency matrix says).
//
// Not thread-safe; load at start.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "knowledge_sources/knowledge_source.h"
#include "scheduler/rulebook.h"

namespace aex::knowledge_sources {

struct LoadedPlugin {
  std::string path;
  std::vector<std::string> knowledge_sources;
};

class PluginRegistry {
 public:
  PluginRegistry() = default;
  ~PluginRegistry();
  PluginRegistry(const PluginRegistry&) = delete;
  PluginRegistry& operator=(const PluginRegistry&) = delete;

  // Opens every plugin in `directory`; returns the refusals (one message each), loads the rest.
  std::vector<std::string> LoadDirectory(const std::string& directory, const scheduler::Rulebook& rules);

  const std::vector<LoadedPlugin>& plugins() const { return plugins_; }
  const KnowledgeSourceList& knowledge_sources() const { return sources_; }

  // Checks one knowledge source against the rules; an empty string when it agrees.
  static std::string Check(const Spec& spec, const scheduler::Rulebook& rules);

 private:
  std::vector<void*> handles_;  // closed after the sources are destroyed
  KnowledgeSourceList sources_;
  std::vector<LoadedPlugin> plugins_;
};

}  // namespace aex::knowledge_sources
