// `stereobench dataset ...`: the dataset subcommands, callable from the stereobench program.
//
//   stereobench dataset synth --scenario NAME --seed N --out DIR [--frames N] [--width W]
//                             [--height H] [--key value ...]
//
// renders a synthetic sequence into DIR (native format) and prints the frames generated and the
// generation speed. Every generator option (synthetic.h, SyntheticOptions) can be given as
// --name value; --list-options prints them with their scenario defaults.
#ifndef STEREOBENCH_DATASETS_DATASET_COMMAND_H_
#define STEREOBENCH_DATASETS_DATASET_COMMAND_H_

#include <string>
#include <vector>

namespace stereobench {
namespace datasets {

// `args` are the words after "dataset". Returns the exit code: 0 on success, 2 on a usage or
// option error (message on stderr), the Error's exit code when generation fails.
int RunDatasetCommand(const std::vector<std::string>& args);

}  // namespace datasets
}  // namespace stereobench

#endif  // STEREOBENCH_DATASETS_DATASET_COMMAND_H_
