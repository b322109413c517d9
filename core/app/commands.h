// The subcommands of the `stereobench` program. Each takes the arguments after its own name and
// returns the process exit code; stereobench::Error escaping one is reported by main().
#ifndef STEREOBENCH_APP_COMMANDS_H_
#define STEREOBENCH_APP_COMMANDS_H_

#include <cstdint>
#include <string>
#include <vector>

namespace stereobench {

using Args = std::vector<std::string>;

int CmdPlugins(const Args& args);   // list plugins (--json)
int CmdValidate(const Args& args);  // check pipeline files
int CmdRun(const Args& args);       // run a pipeline on a dataset
int CmdBench(const Args& args);     // time per frame and stage (cmd_bench.cc)
int CmdEval(const Args& args);      // trajectory metrics (cmd_eval.cc)
int CmdCompare(const Args& args);   // variants x sequences -> report (cmd_compare.cc)
int CmdLive(const Args& args);      // run a pipeline on a live camera (cmd_live.cc)
// render, view, export: runs stereobench-viewer (cmd_viewer.cc); returns only on error.
int CmdViewer(const std::string& subcommand, const Args& args);
// A flag's value: an integer >= min_value (and <= max_value) / a number >= min_value. On anything
// else they print "stereobench COMMAND: FLAG: expected an integer >= MIN, got 'TEXT'" (or "in
// [MIN, MAX]") to stderr and return false (the command then exits 2). cmd_flags.cc.
bool ParseIntegerFlag(const char* command, const std::string& flag, const std::string& text,
                      int64_t min_value, int64_t* out);
bool ParseIntegerFlag(const char* command, const std::string& flag, const std::string& text,
                      int64_t min_value, int64_t max_value, int64_t* out);
bool ParseNumberFlag(const char* command, const std::string& flag, const std::string& text,
                     double min_value, double* out);
// --detect-threads 1|2 (run, bench, live): 2 sets *right_detection_thread (RunOptions), 1 clears
// it; anything else is refused as ParseIntegerFlag does.
bool ParseDetectThreadsFlag(const char* command, const std::string& flag, const std::string& text,
                            bool* right_detection_thread);
// Writes RUN_DIR/map.ply and map.pcd with stereobench-viewer when it is built; false otherwise.
bool ExportRunMap(const std::string& run_dir);

}  // namespace stereobench

#endif  // STEREOBENCH_APP_COMMANDS_H_
