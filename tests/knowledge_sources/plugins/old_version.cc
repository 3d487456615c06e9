// A plugin built for an older API: the registry must refuse it.
#include "knowledge_sources/knowledge_source.h"

extern "C" int aex_plugin_api_version() { return 0; }
extern "C" int aex_plugin_create(void*) { return 0; }
