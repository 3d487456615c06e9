// The hand-made workspace that `aexd demo` writes: one session in which an operator gives
// the workspace, a camera-like step finds one block, and a range-like step measures its top
// surface twice, the second estimate superseding the first and being verified. The values
// are made up by hand (no sensor is involved); they exercise the blackboard end to end.
#pragma once

#include "base/status.h"
#include "blackboard/blackboard.h"

namespace aex::daemon {

Status WriteDemoWorkspace(blackboard::Blackboard& bb);

}  // namespace aex::daemon
