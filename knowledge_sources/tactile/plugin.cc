// The tactile plugin: the pad's mechanisms (knowledge_sources/tactile/sources.h).
#include "knowledge_sources/tactile/sources.h"

AEX_DEFINE_PLUGIN(aex::knowledge_sources::tactile::AddTactileSources)
