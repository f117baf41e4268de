// trajrt: command-line front end. Dispatches `trajrt <command> [args]` to the
// commands listed in kCommands; see commands.h for the conventions.
#include <cstring>
#include <exception>
#include <iostream>

#include "commands.h"
#include "trajrt/version.h"

namespace trajrt::cli {
namespace {

const Command* const kCommands[] = {
    &kInspectCommand,
    &kCheckGoldenCommand,
    &kPredictCommand,
    &kEvalCommand,
    &kPlotCommand,
    &kBenchCommand,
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

int dispatch(int argc, char** argv) {
  if (argc < 2) {
    print_usage(std::cerr);
    return kExitUsage;
  }
  const char* name = argv[1];
  if (std::strcmp(name, "--help") == 0 || std::strcmp(name, "-h") == 0 || std::strcmp(name, "help") == 0) {
    print_usage(std::cout);
    return kExitOk;
  }
  if (std::strcmp(name, "--version") == 0) {
    std::cout << "trajrt " << TRAJRT_VERSION_STRING << "\n";
    return kExitOk;
  }
  for (const Command* c : kCommands) {
    if (std::strcmp(name, c->name) == 0) return c->run(argc - 1, argv + 1);
  }
  std::cerr << "trajrt: unknown command '" << name << "'\n\n";
  print_usage(std::cerr);
  return kExitUsage;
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
