// The `stereobench` program: `stereobench COMMAND [ARGS]`, `stereobench help [COMMAND]`,
// `stereobench --version`. Dispatches to the commands of commands.h.
#include "cli.h"
#include "commands.h"
#include "git_revision.h"
#include "stereobench/error.h"

#include <cstdio>
#include <exception>
#include <string>
#include <vector>

namespace {

using stereobench::Args;

struct Command {
  const char* name;
  const char* synopsis;  // the line of the top-level usage
  int (*run)(const Args& args);
};

int Render(const Args& args) { return stereobench::CmdViewer("render", args); }
int View(const Args& args) { return stereobench::CmdViewer("view", args); }
int Export(const Args& args) { return stereobench::CmdViewer("export", args); }

// Every command, in the order of the usage text.
const Command kCommands[] = {
    {"plugins", "plugins [--json] [--plugin-path DIR]   list plugins and their parameters",
     &stereobench::CmdPlugins},
    {"validate", "validate FILE... [--plugin-path DIR]   check pipeline files without running",
     &stereobench::CmdValidate},
    {"run", "run PIPELINE --dataset SPEC --out DIR  run a pipeline on a dataset",
     &stereobench::CmdRun},
    {"bench", "bench PIPELINE --dataset SPEC [--json] time per frame of every stage",
     &stereobench::CmdBench},
    {"live", "live PIPELINE --camera SPEC [--odometry SPEC] [--record DIR]  run on a live camera",
     &stereobench::CmdLive},
    {"eval", "eval --gt FILE --est FILE              trajectory metrics", &stereobench::CmdEval},
    {"compare", "compare EXPERIMENT --out DIR           run variants x sequences, write a report",
     &stereobench::CmdCompare},
    {"dataset", "dataset synth|info|import|export ...   synthetic sequences, bags, conversions",
     &stereobench::CmdDataset},
    {"render", "render RUN_DIR --out FILE.png          off-screen picture of a run (viewer)",
     &Render},
    {"view", "view RUN_DIR                           interactive window on a run (viewer)", &View},
    {"export", "export RUN_DIR [--out-dir DIR]         map.ply and map.pcd of a run (viewer)",
     &Export},
};

const Command* FindCommand(const std::string& name) {
  for (const Command& c : kCommands) {
    if (name == c.name) return &c;
  }
  return nullptr;
}

std::string Usage() {
  std::string usage =
      "usage: stereobench COMMAND [ARGS]\n"
      "       stereobench help COMMAND [SUB]  a command's usage (as COMMAND [SUB] --help)\n"
      "       stereobench --version\n"
      "\ncommands:\n";
  for (const Command& c : kCommands) usage += std::string("  ") + c.synopsis + "\n";
  usage +=
      "\nevery option takes its value as --name VALUE or --name=VALUE\n"
      "dataset specs: synthetic:NAME?seed=N&key=value, native:DIR, kitti:DIR, euroc:DIR, "
      "rosbag:BAG\n";
  return usage;
}

void PrintUsage(FILE* out) { std::fputs(Usage().c_str(), out); }

int UnknownCommand(const std::string& name) {
  std::fprintf(stderr, "stereobench: unknown command '%s'\n\n", name.c_str());
  PrintUsage(stderr);
  return 2;
}

int Dispatch(const Command& command, const Args& args) {
  try {
    return command.run(args);
  } catch (const stereobench::Error& e) {
    std::fprintf(stderr, "stereobench %s: %s\n", command.name, e.what());
    return e.exit_code();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "stereobench %s: internal error: %s\n", command.name, e.what());
    return 1;
  }
}

}  // namespace

int main(int argc, char** argv) {
  // The program's own options come before the command.
  bool version = false;
  std::vector<std::string> words;
  if (const int rc = stereobench::ParseProgramLine(argc, argv, Usage().c_str(), &version, &words);
      rc >= 0) {
    return rc;
  }
  if (version) {
    std::printf("stereobench %s (git %s)\n", STEREOBENCH_VERSION, STEREOBENCH_GIT_REVISION);
    return 0;
  }
  if (words.empty()) {
    PrintUsage(stderr);
    return 2;
  }
  if (words[0].size() > 1 && words[0][0] == '-') {
    std::fprintf(stderr, "stereobench: unknown option '%s'\n\n", words[0].c_str());
    PrintUsage(stderr);
    return 2;
  }
  if (words[0] == "help") {
    if (words.size() == 1) {
      PrintUsage(stdout);
      return 0;
    }
    const Command* command = FindCommand(words[1]);
    if (command == nullptr) return UnknownCommand(words[1]);
    // `help dataset synth`: the words after the command's name go along (a subcommand's usage).
    Args args(words.begin() + 2, words.end());
    args.push_back("--help");
    return Dispatch(*command, args);
  }
  const Command* command = FindCommand(words[0]);
  if (command == nullptr) return UnknownCommand(words[0]);
  return Dispatch(*command, Args(words.begin() + 1, words.end()));
}
