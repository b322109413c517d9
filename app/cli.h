// One command's command line, parsed with CLI11 the same way for every command of both programs
// (stereobench and stereobench-viewer):
//
//   --help, -h         prints the command's usage on stdout; the command exits 0
//   --name VALUE       and --name=VALUE, for every option
//   a repeated option  refused unless declared repeatable (--plugin-path, --set): "given 2 times"
//   an unknown option  "unknown option '--bogus'"; an extra word: "unexpected argument 'x'"
//
// Every error is one line on stderr, "PROGRAM COMMAND: FLAG: what was expected", followed by the
// usage, and the command exits 2. Option values are kept as text: each command checks them with
// its own functions (ParseIntegerFlag, ...), so that their messages stay the command's.
#ifndef STEREOBENCH_APP_CLI_H_
#define STEREOBENCH_APP_CLI_H_

#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

// CLI11 stays inside cli.cc: its header alone costs seconds of compile time in every file that
// includes it. Callers hold options as opaque handles.
namespace CLI {
class App;
class Option;
}  // namespace CLI

namespace stereobench {

class CommandLine {
 public:
  // `name` as it appears in messages ("stereobench run", "stereobench-viewer export"); `usage`
  // is what --help prints (and what follows a usage error).
  CommandLine(std::string name, std::string usage);
  ~CommandLine();
  CommandLine(const CommandLine&) = delete;
  CommandLine& operator=(const CommandLine&) = delete;

  // An option with one value ("--out", "--quiet,-q" style names); refused when given twice.
  const CLI::Option* Value(const std::string& names, std::string* out);
  const CLI::Option* Value(const std::string& names, std::optional<std::string>* out);
  // An option that may be given any number of times, each value appended.
  const CLI::Option* Repeated(const std::string& names, std::vector<std::string>* out);
  // A flag without value; giving it twice is harmless and allowed.
  const CLI::Option* Flag(const std::string& names, bool* out);
  // The first free word that is not an option (PIPELINE, RUN_DIR, ...); "" when none.
  const CLI::Option* Positional(const std::string& name, std::string* out);
  // Every free word that is not an option (validate's FILE...).
  const CLI::Option* Positionals(const std::string& name, std::vector<std::string>* out);

  // Options given more than once are taken as the last one (compare --collect appends flags to
  // the saved command line, and a later flag overrides a saved one).
  void AllowRepeats() { allow_repeats_ = true; }
  // Appended to the "unknown option" message ("generator options: ...").
  void SetUnknownOptionNote(std::string note) { unknown_option_note_ = std::move(note); }

  // Parses `args` (the words after the command's name). Returns -1 when the command should go
  // on, else its exit code: 0 after --help, 2 after a usage error (the message is printed).
  int Parse(const std::vector<std::string>& args);

  // The options in the order they were given (an option given n times appears n times).
  std::vector<const CLI::Option*> parse_order() const;
  // The values an option was given, in order (one per occurrence).
  const std::vector<std::string>& Results(const CLI::Option* option) const;
  const std::string& usage() const { return usage_; }

  // Prints "NAME: MESSAGE" and the usage on stderr and returns 2: a usage error found after
  // Parse() (a missing required option).
  int UsageError(const std::string& message) const;

 private:
  std::string name_;
  std::string usage_;
  std::unique_ptr<CLI::App> app_;
  std::vector<const CLI::Option*> single_;  // options refused when repeated
  bool allow_repeats_ = false;
  std::string unknown_option_note_;
};

// The program's own words before the command (`stereobench --version`, `--help`): on return -1,
// `*version` and the command's words (its name first) in `*words`; else the exit code, after
// printing `usage` (0 for --help) or an error and the usage (2).
int ParseProgramLine(int argc, char** argv, const char* usage, bool* version,
                     std::vector<std::string>* words);

}  // namespace stereobench

#endif  // STEREOBENCH_APP_CLI_H_
