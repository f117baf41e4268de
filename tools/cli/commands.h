// The `trajrt` subcommands. To add one: write <name>_command.cpp defining a
// Command whose run() reads its arguments with an ArgParser (arg_parser.h: one
// line per option), declare it here, list it in kCommands (main.cpp) and in
// CMakeLists.txt, and pin its --help and usage errors in tests/cli/usage/.
//
// Exit codes every command follows: 0 success, 1 the command ran but its
// check failed (e.g. a golden mismatch), 2 unusable input (bad arguments,
// unreadable or invalid model file). Errors go to stderr.
#pragma once

#include <ostream>

namespace trajrt::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitUsage = 2;

struct Command {
  const char* name;
  const char* summary;  // one line for `trajrt --help`
  // argv[0] is the command name; argv[1..argc) its arguments.
  int (*run)(int argc, char** argv);
  void (*print_help)(std::ostream& os);
};

extern const Command kInspectCommand;
extern const Command kCheckGoldenCommand;
extern const Command kPredictCommand;
extern const Command kEvalCommand;
extern const Command kPlotCommand;
extern const Command kBenchCommand;

}  // namespace trajrt::cli
