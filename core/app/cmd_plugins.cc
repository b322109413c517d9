// Placeholder until the plugins command lands.
#include "commands.h"
#include "stereobench/error.h"

namespace stereobench {

int CmdPlugins(const Args&) { throw Error(ErrorCode::kInternal, "plugins: not built yet"); }

}  // namespace stereobench
