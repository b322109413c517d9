// Placeholder until the run command lands.
#include "commands.h"
#include "stereobench/error.h"

namespace stereobench {

int CmdRun(const Args&) { throw Error(ErrorCode::kInternal, "run: not built yet"); }

}  // namespace stereobench
