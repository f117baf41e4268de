// trajrt: command-line front end. Dispatches `trajrt <command> [args]` to the
// commands listed in kCommands; see commands.h for the conventions.
#include <cstring>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "arg_parser.h"
#include "commands.h"
#include "trajrt/version.h"

namespace trajrt::cli {
namespace {

const Command* const kCommands[] = {
    &kInspectCommand, &kCheckGoldenCommand, &kPredictCommand, &kEvalCommand, &kPlotCommand, &kBenchCommand,
};

void print_usage(std::ostream& os) {
  os << "usage: trajrt <command> [args]\n"
        "\n"
        "commands:\n";
  for (const Command* c : kCommands) {
    os << "  " << c->name;
    for (size_t pad = std::strlen(c->name); pad < 14; ++pad) os << ' ';
    os << c->summary << "\n";
  }
  os << "\n"
        "  --help        show this help ('trajrt <command> --help' describes a command)\n"
        "  --version     print the trajrt version\n";
}

// An unknown command gets the list of the known ones.
constexpr UsageMessage kUnknownCommand{"unknown command '{arg}'\n", true};

int dispatch(int argc, char** argv) {
  ArgParser args("", print_usage, {kUnknownCommand, {}, {}, {}});
  args.ending_flag("--version", [] {
    std::cout << "trajrt " << TRAJRT_VERSION_STRING << "\n";
    return kExitOk;
  });
  args.stop_at_first_word();
  if (auto exit = args.parse(argc, argv)) return *exit;
  std::vector<std::string> words = args.rest();
  if (words.empty()) {
    print_usage(std::cerr);
    return kExitUsage;
  }
  if (words[0] == "help") {
    print_usage(std::cout);
    return kExitOk;
  }
  for (const Command* c : kCommands) {
    if (words[0] != c->name) continue;
    std::vector<char*> command_argv;  // the command's argv: its name, then its arguments
    for (std::string& w : words) command_argv.push_back(w.data());
    command_argv.push_back(nullptr);
    return c->run(static_cast<int>(words.size()), command_argv.data());
  }
  return args.fail(kUnknownCommand, words[0]);
}

}  // namespace
}  // namespace trajrt::cli

int main(int argc, char** argv) {
  try {
    return trajrt::cli::dispatch(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "trajrt: internal error: " << e.what() << "\n";
    return 70;  // EX_SOFTWARE: a bug, not bad input
  }
}
