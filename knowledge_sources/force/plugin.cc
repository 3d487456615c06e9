// The force plugin: the wrist sensor's mechanisms (knowledge_sources/force/sources.h).
#include "knowledge_sources/force/sources.h"

AEX_DEFINE_PLUGIN(aex::knowledge_sources::force::AddForceSources)
