// CommandLine (cli.h): CLI11 with the conventions every command shares.
#include "cli.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <utility>

namespace stereobench {
namespace {

// "--out" for an option named "--out,-o"; the positional's own name otherwise.
std::string DisplayName(const CLI::Option& option) {
  const std::vector<std::string>& longs = option.get_lnames();
  if (!longs.empty()) return "--" + longs.front();
  const std::vector<std::string>& shorts = option.get_snames();
  if (!shorts.empty()) return "-" + shorts.front();
  return option.get_name();
}

}  // namespace

CommandLine::CommandLine(std::string name, std::string usage)
    : name_(std::move(name)), usage_(std::move(usage)), app_(std::make_unique<CLI::App>()) {
  app_->set_help_flag("--help,-h");
  // Unknown words are collected and reported here, in the project's words.
  app_->allow_extras();
}

CommandLine::~CommandLine() = default;

std::vector<const CLI::Option*> CommandLine::parse_order() const {
  const std::vector<CLI::Option*>& order = app_->parse_order();
  return std::vector<const CLI::Option*>(order.begin(), order.end());
}

const std::vector<std::string>& CommandLine::Results(const CLI::Option* option) const {
  return option->results();
}

const CLI::Option* CommandLine::Value(const std::string& names, std::string* out) {
  CLI::Option* option =
      app_->add_option(names, *out)->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  single_.push_back(option);
  return option;
}

const CLI::Option* CommandLine::Value(const std::string& names, std::optional<std::string>* out) {
  CLI::Option* option =
      app_->add_option_function<std::string>(names, [out](const std::string& v) { *out = v; })
          ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  single_.push_back(option);
  return option;
}

const CLI::Option* CommandLine::Repeated(const std::string& names, std::vector<std::string>* out) {
  // One value per occurrence ("--plugin-path A B" is not two folders).
  return app_->add_option(names, *out)
      ->allow_extra_args(false)
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
}

const CLI::Option* CommandLine::Flag(const std::string& names, bool* out) {
  return app_->add_flag(names, *out)->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
}

const CLI::Option* CommandLine::Positional(const std::string& name, std::string* out) {
  return app_->add_option(name, *out);
}

const CLI::Option* CommandLine::Positionals(const std::string& name,
                                            std::vector<std::string>* out) {
  return app_->add_option(name, *out);
}

int CommandLine::UsageError(const std::string& message) const {
  std::fprintf(stderr, "%s: %s\n%s", name_.c_str(), message.c_str(), usage_.c_str());
  return 2;
}

int CommandLine::Parse(const std::vector<std::string>& args) {
  // CLI11 takes a vector in reverse order.
  std::vector<std::string> reversed(args.rbegin(), args.rend());
  try {
    app_->parse(reversed);
  } catch (const CLI::CallForHelp&) {
    std::fputs(usage_.c_str(), stdout);
    return 0;
  } catch (const CLI::ArgumentMismatch& e) {
    // "--gt: 1 required TEXT missing": the option's name comes first.
    std::string message = e.what();
    const size_t colon = message.find(": ");
    if (colon != std::string::npos && message.find("missing") != std::string::npos) {
      message = message.substr(0, colon) + ": expected a value";
    }
    return UsageError(message);
  } catch (const CLI::ParseError& e) {
    return UsageError(e.what());
  }
  for (const std::string& extra : app_->remaining()) {
    if (extra.size() > 1 && extra[0] == '-') {
      return UsageError("unknown option '" + extra + "'" +
                        (unknown_option_note_.empty() ? "" : " (" + unknown_option_note_ + ")"));
    }
    return UsageError("unexpected argument '" + extra + "'");
  }
  if (!allow_repeats_) {
    for (const CLI::Option* option : single_) {
      if (option->count() > 1) {
        return UsageError(DisplayName(*option) + ": given " + std::to_string(option->count()) +
                          " times; give it once");
      }
    }
  }
  return -1;
}

int ParseProgramLine(int argc, char** argv, const char* usage, bool* version,
                     std::vector<std::string>* words) {
  // Everything from the command's name on is the command's (prefix_command).
  CLI::App app;
  app.set_help_flag("--help,-h");
  app.prefix_command();
  app.add_flag("--version", *version);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::fputs(usage, stdout);
    return 0;
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "stereobench: %s\n\n%s", e.what(), usage);
    return 2;
  }
  *words = app.remaining();
  return -1;
}

}  // namespace stereobench
