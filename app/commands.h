// The commands of the `stereobench` program, one cmd_*.cc each. Each takes the arguments after its
// own name and returns the process exit code; stereobench::Error escaping one is reported by
// main(). Each parses its arguments with CommandLine (cli.h): `CMD --help` prints its usage on
// stdout and exits 0, a usage error exits 2.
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
int CmdDataset(const Args& args);   // dataset SUBCOMMAND ... (cmd_dataset.cc)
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
// Writes RUN_DIR/map.ply and map.pcd with stereobench-viewer (cmd_viewer.cc): true once they are
// written, false when the viewer is not built. Throws Error(kIo) with the viewer's message
// ("RUN_DIR/map.ply: cannot write PLY: No space left on device") when it cannot write them.
bool ExportRunMap(const std::string& run_dir);

// Checks of output folders against what would be lost by writing into them (run, live;
// cmd_flags.cc). Each throws Error(kConfig), so that the command exits 2 before it writes
// anything, with a message that names the flag, the folder and what is in the way.
//
// A folder or file that a command reads, as the user named it ("--dataset native:/data/s1") and
// its path.
struct InputLocation {
  std::string what;
  std::string path;
};
// Refuses an output folder that is, contains or lies inside one of `inputs` (the paths compared
// after std::filesystem::weakly_canonical, so that "D", "./D/" and a link to D are one folder).
void RefuseOutputOverlappingInputs(const std::string& out_flag, const std::string& out_dir,
                                   const std::vector<InputLocation>& inputs);
// Refuses an output folder that exists, is not empty and is not a run folder: a run folder holds
// manifest.yaml, or nothing but the files a run owns (RunFolderFiles() in host/run_outputs.h and
// their temporaries) and `own_file` (the pipeline file when it sits there; "" for none). The
// message names the folder and its first entry that is not the run's, then `advice`.
void RefuseForeignOutputFolder(const std::string& out_flag, const std::string& out_dir,
                               const std::string& own_file, const std::string& advice);
// Refuses a folder that exists and is not empty (live --record: a recording starts from nothing).
void RefuseNonEmptyFolder(const std::string& flag, const std::string& dir,
                          const std::string& advice);

}  // namespace stereobench

#endif  // STEREOBENCH_APP_COMMANDS_H_
