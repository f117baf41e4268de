// trajrt inspect FILE [--json]: load a model (all load-time checks) and print
// its summary.
#include <iostream>
#include <string>

#include "arg_parser.h"
#include "commands.h"
#include "trajrt/inspect.h"
#include "trajrt/model_graph.h"

namespace trajrt::cli {
namespace {

void print_help(std::ostream& os) {
  os << "usage: trajrt inspect FILE.trajrt [--json]\n"
        "\n"
        "Loads FILE (verifies and validates it) and prints its provenance, environment,\n"
        "hyperparameters, the model's options in words (agent types, latent N x K and the\n"
        "K^N joint modes, history and horizon, edge encoding and influence, p(z|x),\n"
        "decoder, robot future; per agent type its dynamics and map encoder), every agent\n"
        "type's graphs with their ops, value and parameter shapes, and the parameter counts.\n"
        "\n"
        "  --json    print the summary as one JSON document\n"
        "  --help    show this help\n";
}

constexpr UsageErrors kUsageErrors{{"unknown option '{arg}'", true}, {}, {"more than one FILE given"}, {}};

int run(int argc, char** argv) {
  std::string path;
  bool json = false;
  ArgParser args("inspect", print_help, kUsageErrors);
  args.flag("--json", json);
  args.positional("FILE", path);
  if (auto exit = args.parse(argc, argv)) return *exit;
  if (path.empty()) return args.fail({"missing FILE", true}, "");
  auto model = Model::load(path);
  if (!model.ok()) {
    std::cerr << "trajrt inspect: " << model.status() << "\n";
    return kExitUsage;
  }
  if (json) {
    print_model_summary_json(**model, std::cout);
  } else {
    print_model_summary(**model, std::cout);
  }
  return std::cout.good() ? kExitOk : kExitFailure;
}

}  // namespace

const Command kInspectCommand{"inspect", "print a model file's contents (ops, shapes, hyperparameters)", run,
                              print_help};

}  // namespace trajrt::cli
