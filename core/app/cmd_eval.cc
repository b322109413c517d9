// Placeholder until the eval command lands.
#include "commands.h"
#include "stereobench/error.h"

namespace stereobench {

int CmdEval(const Args&) { throw Error(ErrorCode::kInternal, "eval: not built yet"); }

}  // namespace stereobench
