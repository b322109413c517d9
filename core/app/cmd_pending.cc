// Subcommands whose implementation has not landed yet.
#include "commands.h"
#include "stereobench/error.h"

namespace stereobench {

int CmdValidate(const Args&) { throw Error(ErrorCode::kInternal, "validate: not built yet"); }
int CmdRun(const Args&) { throw Error(ErrorCode::kInternal, "run: not built yet"); }
int CmdEval(const Args&) { throw Error(ErrorCode::kInternal, "eval: not built yet"); }
int CmdPlugins(const Args&) { throw Error(ErrorCode::kInternal, "plugins: not built yet"); }

}  // namespace stereobench
