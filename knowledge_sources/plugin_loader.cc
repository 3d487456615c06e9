#include "knowledge_sources/plugin_loader.h"

#include <dlfcn.h>

#include <algorithm>
#include <filesystem>
#include <set>

namespace aex::knowledge_sources {

PluginRegistry::~PluginRegistry() {
  sources_.clear();  // their code lives in the libraries: destroy them first
  for (void* h : handles_) dlclose(h);
}

std::string PluginRegistry::Check(const Spec& spec, const rules::Rulebook& rules) {
  const std::string who = "knowledge source '" + spec.name + "'";
  if (spec.name.empty()) return "a knowledge source has no name";
  if (spec.sensor != "none" && rules.sensor(spec.sensor) == nullptr) {
    return who + " uses unknown sensor '" + spec.sensor + "'; expected one of rules/sensors.json";
  }
  for (const auto* list : {&spec.needs, &spec.produces}) {
    for (const std::string& d : *list) {
      if (rules.descriptor(d) == nullptr) {
        return who + " names unknown descriptor '" + d + "'; add it to rules/descriptors.json";
      }
    }
  }
  // Its sensor must be one the rules let extract each product (Table 3.5).
  if (spec.sensor != "none") {
    for (const std::string& d : spec.produces) {
      if (rules.extraction(d, spec.sensor) == nullptr) {
        return who + " produces '" + d + "' with sensor '" + spec.sensor +
               "', which rules/costs.json does not list as able to extract it";
      }
    }
  }
  // What it needs must be what the rules say its products depend on (Table 3.4).
  std::set<std::string> needs(spec.needs.begin(), spec.needs.end());
  for (const std::string& d : spec.produces) {
    for (const std::string& dep : rules.descriptor(d)->depends_on) {
      if (!needs.count(dep) &&
          std::find(spec.produces.begin(), spec.produces.end(), dep) == spec.produces.end()) {
        return who + " produces '" + d + "', which depends on '" + dep +
               "' (rules/descriptors.json), but does not declare that it needs it";
      }
    }
  }
  return "";
}

std::vector<std::string> PluginRegistry::LoadDirectory(const std::string& directory,
                                                       const rules::Rulebook& rules) {
  std::vector<std::string> refused;
  std::error_code ec;
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(directory, ec)) {
    const std::string name = e.path().filename().string();
    if (e.is_regular_file() && name.rfind("lib", 0) == 0 && e.path().extension() == ".so")
      files.push_back(e.path());
  }
  if (ec) return {directory + ": cannot list the plugin directory: " + ec.message()};
  std::sort(files.begin(), files.end());
  for (const auto& path : files) {
    const std::string p = path.string();
    void* handle = dlopen(p.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (handle == nullptr) {
      refused.push_back(p + ": refused: cannot load it (" + std::string(dlerror()) + ")");
      continue;
    }
    auto version = reinterpret_cast<int (*)()>(dlsym(handle, "aex_plugin_api_version"));
    auto create = reinterpret_cast<int (*)(void*)>(dlsym(handle, "aex_plugin_create"));
    if (version == nullptr || create == nullptr) {
      refused.push_back(
          p + ": refused: not an aex plugin (no aex_plugin_api_version or aex_plugin_create)");
      dlclose(handle);
      continue;
    }
    if (version() != kPluginApiVersion) {
      refused.push_back(p + ": refused: built for plugin API version " + std::to_string(version()) +
                        ", this aexd speaks version " + std::to_string(kPluginApiVersion) +
                        "; rebuild it");
      dlclose(handle);
      continue;
    }
    KnowledgeSourceList list;
    if (const int code = create(&list); code != 0) {
      refused.push_back(p + ": refused: its aex_plugin_create failed" +
                        (code == kPluginCreateThrew ? std::string(" (it threw)")
                                                    : " (code " + std::to_string(code) + ")"));
      list.clear();
      dlclose(handle);
      continue;
    }
    std::string problem;
    std::set<std::string> names;
    for (const auto& ks : list) {
      if (problem.empty()) problem = Check(ks->spec(), rules);
      if (!problem.empty()) continue;
      const std::string& name = ks->spec().name;
      if (const std::string other = OriginOf(name); !other.empty()) {
        problem = "knowledge source '" + name + "' is already loaded from " + other;
      } else if (!names.insert(name).second) {
        problem = "knowledge source '" + name + "' is defined twice in it";
      }
    }
    if (!problem.empty()) {
      refused.push_back(p + ": refused: " + problem);
      list.clear();
      dlclose(handle);
      continue;
    }
    LoadedPlugin loaded{p, {}};
    for (auto& ks : list) {
      loaded.knowledge_sources.push_back(ks->spec().name);
      sources_.push_back(std::move(ks));
      origins_.push_back(p);
    }
    plugins_.push_back(std::move(loaded));
    handles_.push_back(handle);
  }
  return refused;
}

std::string PluginRegistry::OriginOf(const std::string& name) const {
  for (size_t i = 0; i < sources_.size(); ++i) {
    if (sources_[i]->spec().name == name) return origins_[i];
  }
  return "";
}

KnowledgeSource* PluginRegistry::Find(const std::string& name) const {
  for (const auto& ks : sources_) {
    if (ks->spec().name == name) return ks.get();
  }
  return nullptr;
}

std::string PluginRegistry::Add(std::unique_ptr<KnowledgeSource> source, const std::string& origin,
                                const rules::Rulebook& rules) {
  std::string problem = Check(source->spec(), rules);
  if (problem.empty()) {
    if (const std::string other = OriginOf(source->spec().name); !other.empty()) {
      problem = "knowledge source '" + source->spec().name + "' is already loaded from " + other;
    }
  }
  if (!problem.empty()) return origin + ": refused: " + problem;
  sources_.push_back(std::move(source));
  origins_.push_back(origin);
  return "";
}

}  // namespace aex::knowledge_sources
