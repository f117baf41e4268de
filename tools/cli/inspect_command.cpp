// trajrt inspect FILE [--json]: load a model (all load-time checks) and print
// its summary, and the decoder precision a predictor runs it at on this CPU.
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "arg_parser.h"
#include "commands.h"
#include "precision_flag.h"
#include "trajrt/inspect.h"
#include "trajrt/kernels/kernel_table.h"
#include "trajrt/model_graph.h"

namespace trajrt::cli {
namespace {

void print_help(std::ostream& os) {
  os << "usage: trajrt inspect FILE.trajrt [--precision fp32|bf16] [--json]\n"
        "\n"
        "Loads FILE (verifies and validates it) and prints its provenance, environment,\n"
        "hyperparameters, the model's options in words (agent types, latent N x K and the\n"
        "K^N joint modes, history and horizon, edge encoding and influence, p(z|x),\n"
        "decoder, robot future; per agent type its dynamics and map encoder), every agent\n"
        "type's graphs with their ops, value and parameter shapes, and the parameter counts.\n"
        "\n"
        "  --precision P  the precision a predictor is asked for (default fp32): the summary\n"
        "                 ends with the one that runs on this CPU (bf16 needs avx512_bf16;\n"
        "                 JSON \"precision\" and \"precisions_available\")\n"
        "  --json         print the summary as one JSON document\n"
        "  --help         show this help\n";
}

constexpr UsageErrors kUsageErrors{{"unknown option '{arg}'", true}, {}, {"more than one FILE given"}, {}};

int run(int argc, char** argv) {
  std::string path, precision_arg = "fp32";
  bool json = false;
  ArgParser args("inspect", print_help, kUsageErrors);
  args.flag("--json", json);
  args.text("--precision", precision_arg);
  args.positional("FILE", path);
  if (auto exit = args.parse(argc, argv)) return *exit;
  if (path.empty()) return args.fail({"missing FILE", true}, "");
  Precision asked = Precision::fp32;
  if (!parse_precision_flag("inspect", precision_arg, &asked)) return kExitUsage;
  // What a predictor on the fastest path runs (Predictor::precision: bf16 needs the bf16 product).
  const bool bf16 = kernels::select_kernels()->linear_packed_bf16 != nullptr;
  const Precision runs = bf16 ? asked : Precision::fp32;
  auto model = Model::load(path);
  if (!model.ok()) {
    std::cerr << "trajrt inspect: " << model.status() << "\n";
    return kExitUsage;
  }
  if (json) {
    std::ostringstream summary;
    print_model_summary_json(**model, summary);
    nlohmann::ordered_json j = nlohmann::ordered_json::parse(summary.str());
    j["precision"] = precision_name(runs);
    j["precisions_available"] = bf16 ? std::vector<std::string>{"fp32", "bf16"} : std::vector<std::string>{"fp32"};
    std::cout << j.dump(2) << "\n";
  } else {
    print_model_summary(**model, std::cout);
    std::cout << "precision: " << precision_name(runs) << " (bf16 "
              << (bf16 ? "available" : "not available: needs avx512_bf16") << " on this CPU; --precision bf16)\n";
  }
  return std::cout.good() ? kExitOk : kExitFailure;
}

}  // namespace

const Command kInspectCommand{"inspect", "print a model file's contents (ops, shapes, hyperparameters)", run,
                              print_help};

}  // namespace trajrt::cli
