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
#include "rules/rulebook.h"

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
  // A plugin is refused whole when one of its knowledge sources disagrees with the rules or has
  // the name of one already loaded (the message names both plugins), or when its entry point
  // throws.
  std::vector<std::string> LoadDirectory(const std::string& directory,
                                         const rules::Rulebook& rules);
  // Adds a knowledge source built into aexd (the data integration), checked as a plugin's is;
  // `origin` names it in messages. An empty string when added, else why it was refused.
  std::string Add(std::unique_ptr<KnowledgeSource> source, const std::string& origin,
                  const rules::Rulebook& rules);
  // The knowledge source of that name; nullptr when none is loaded.
  KnowledgeSource* Find(const std::string& name) const;

  const std::vector<LoadedPlugin>& plugins() const { return plugins_; }
  const KnowledgeSourceList& knowledge_sources() const { return sources_; }

  // Checks one knowledge source against the rules; an empty string when it agrees.
  static std::string Check(const Spec& spec, const rules::Rulebook& rules);

 private:
  // Where the knowledge source of that name came from, or "".
  std::string OriginOf(const std::string& name) const;

  std::vector<void*> handles_;  // closed after the sources are destroyed
  KnowledgeSourceList sources_;
  std::vector<std::string> origins_;  // per source: its plugin's path, or the built-in origin
  std::vector<LoadedPlugin> plugins_;
};

}  // namespace aex::knowledge_sources
