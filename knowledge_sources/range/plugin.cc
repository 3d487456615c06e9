// The range plugin: the point laser's mechanisms (knowledge_sources/range/sources.h).
#include "knowledge_sources/range/sources.h"

AEX_DEFINE_PLUGIN(aex::knowledge_sources::range::AddRangeSources)
