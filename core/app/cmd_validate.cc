// Placeholder until the validate command lands.
#include "commands.h"
#include "stereobench/error.h"

namespace stereobench {

int CmdValidate(const Args&) { throw Error(ErrorCode::kInternal, "validate: not built yet"); }

}  // namespace stereobench
