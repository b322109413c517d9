// The subcommands of the `stereobench` program. Each takes the arguments after its own name and
// returns the process exit code; stereobench::Error escaping one is reported by main().
#ifndef STEREOBENCH_APP_COMMANDS_H_
#define STEREOBENCH_APP_COMMANDS_H_

#include <string>
#include <vector>

namespace stereobench {

using Args = std::vector<std::string>;

int CmdPlugins(const Args& args);   // list plugins (--json)
int CmdValidate(const Args& args);  // check pipeline files
int CmdRun(const Args& args);       // run a pipeline on a dataset
int CmdEval(const Args& args);      // trajectory metrics (cmd_eval.cc)
int CmdLive(const Args& args);      // run a pipeline on a live camera (cmd_live.cc)
// render, view, export: runs stereobench-viewer (cmd_viewer.cc); returns only on error.
int CmdViewer(const std::string& subcommand, const Args& args);

}  // namespace stereobench

#endif  // STEREOBENCH_APP_COMMANDS_H_
