// The vision plugin: the camera's mechanisms (knowledge_sources/vision/sources.h).
#include "knowledge_sources/vision/sources.h"

AEX_DEFINE_PLUGIN(aex::knowledge_sources::vision::AddVisionSources)
