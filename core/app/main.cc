// The `stereobench` command: dispatches to the subcommands of commands.h.
#include "commands.h"
#include "stereobench/datasets/dataset_command.h"
#include "stereobench/error.h"

#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

namespace {

void PrintUsage(FILE* out) {
  std::fprintf(
      out,
      "usage: stereobench COMMAND [ARGS]\n"
      "\n"
      "commands:\n"
      "  plugins [--json] [--plugin-path DIR]   list plugins and their parameters\n"
      "  validate FILE... [--plugin-path DIR]   check pipeline files without running\n"
      "  run PIPELINE --dataset SPEC --out DIR  run a pipeline on a dataset\n"
      "  live PIPELINE --camera SPEC [--odometry SPEC] [--record DIR]  run on a live camera\n"
      "  eval --gt FILE --est FILE              trajectory metrics\n"
      "  compare EXPERIMENT --out DIR           run variants x sequences, write a report\n"
      "  dataset synth --scenario NAME --seed N --out DIR\n"
      "\n"
      "dataset specs: synthetic:NAME?seed=N&key=value, native:DIR, kitti:DIR, euroc:DIR\n");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0) {
    PrintUsage(argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  const std::string command = argv[1];
  const stereobench::Args args(argv + 2, argv + argc);
  try {
    if (command == "plugins") return stereobench::CmdPlugins(args);
    if (command == "validate") return stereobench::CmdValidate(args);
    if (command == "run") return stereobench::CmdRun(args);
    if (command == "bench") return stereobench::CmdBench(args);
    if (command == "eval") return stereobench::CmdEval(args);
    if (command == "compare") return stereobench::CmdCompare(args);
    if (command == "live") return stereobench::CmdLive(args);
    if (command == "render" || command == "view" || command == "export") {
      return stereobench::CmdViewer(command, args);
    }
    if (command == "dataset") return stereobench::datasets::RunDatasetCommand(args);
    std::fprintf(stderr, "stereobench: unknown command '%s'\n\n", command.c_str());
    PrintUsage(stderr);
    return 2;
  } catch (const stereobench::Error& e) {
    std::fprintf(stderr, "stereobench %s: %s\n", command.c_str(), e.what());
    return e.exit_code();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "stereobench %s: internal error: %s\n", command.c_str(), e.what());
    return 1;
  }
}
