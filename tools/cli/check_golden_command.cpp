// trajrt check-golden --model M.trajrt --golden FILE.json [--json]
// Rebuilds every case of a golden file from its scene, runs trajrt and prints
// the max error of every field. Exit 0: all within tolerance; 1: some field is
// not; 2: unusable input. Others script against this: keep it stable.
#include <iostream>
#include <string>

#include "arg_parser.h"
#include "commands.h"
#include "golden_check.h"
#include "online_golden_check.h"
#include "precision_flag.h"

namespace trajrt::cli {
namespace {

void print_help(std::ostream& os) {
  os << "usage: trajrt check-golden --model M.trajrt --golden FILE.json [--kernels PATH]\n"
        "                           [--precision fp32|bf16] [--json]\n"
        "\n"
        "Rebuilds every case of a Trajectron++ golden file (tpp-golden-1) from its scene,\n"
        "runs the model and prints the largest error of every compared field against its\n"
        "tolerance (x_st, states_st, edge_scaling 1e-6; x_enc, pz 1e-5; map patches 1e-4;\n"
        "ml, modes, ml_gmm mus 1e-4 m; ml_gmm cov 1e-4 relative). Unicycle (vehicle)\n"
        "trajectories are judged by the file's float64 twins (ml_f64, modes_f64,\n"
        "ml_gmm_f64) at 2e-4 m and 2e-4 relative; a Unicycle case without them is\n"
        "unusable input.\n"
        "An online golden file (tpp-online-golden-1) is streamed step by step through the\n"
        "online predictor in incremental mode and every recorded step compared under the\n"
        "same contract (pz 1e-5; ml, modes 1e-4 m; vehicles ml_f64, modes_f64 2e-4 m).\n"
        "\n"
        "  --model M    the converted model\n"
        "  --golden F   the golden file\n"
        "  --kernels P  force a kernel path: avx512, avx2 or scalar (default: the fastest)\n"
        "  --precision P  fp32 (default) or bf16 (offline goldens only; the goldens are the\n"
        "               fp32 contract, which bf16 exceeds: the text adds each field's p99 error)\n"
        "  --json       print the result as one JSON object on the last line\n"
        "  --help       show this help\n"
        "\n"
        "exit status: 0 all fields within tolerance, 1 some field is not, 2 unusable input\n";
}

constexpr UsageMessage kUnexpected{"unexpected argument '{arg}'", true};
constexpr UsageErrors kUsageErrors{kUnexpected, {}, {}, kUnexpected};

int run(int argc, char** argv) {
  std::string model_path, golden_path, kernels, precision_arg = "fp32";
  bool json = false;
  ArgParser args("check-golden", print_help, kUsageErrors);
  args.flag("--json", json);
  args.text("--model", model_path);
  args.text("--golden", golden_path);
  args.text("--kernels", kernels);
  args.text("--precision", precision_arg);
  if (auto exit = args.parse(argc, argv)) return *exit;
  if (model_path.empty() || golden_path.empty()) {
    std::cerr << "trajrt check-golden: --model and --golden are required\n";
    return kExitUsage;
  }
  Precision precision = Precision::fp32;
  if (!parse_precision_flag("check-golden", precision_arg, &precision)) return kExitUsage;
  auto model = Model::load(model_path);
  if (!model.ok()) {
    std::cerr << "trajrt check-golden: " << model.status() << "\n";
    return kExitUsage;
  }
  if (golden::golden_format(golden_path) == "tpp-online-golden-1") {
    if (precision != Precision::fp32) {
      std::cerr << "trajrt check-golden: --precision bf16 checks offline goldens only\n";
      return kExitUsage;
    }
    auto online = golden::OnlineGoldenFile::load(golden_path);
    if (!online.ok()) {
      std::cerr << "trajrt check-golden: " << online.status() << "\n";
      return kExitUsage;
    }
    auto result = golden::check_online_golden(*model, *online, kernels.empty() ? nullptr : kernels.c_str());
    if (!result.ok()) {
      std::cerr << "trajrt check-golden: " << result.status() << "\n";
      return kExitUsage;
    }
    std::cout << (json ? result->to_json() + "\n" : result->to_text());
    return result->ok() ? kExitOk : kExitFailure;
  }
  auto golden = golden::GoldenFile::load(golden_path);
  if (!golden.ok()) {
    std::cerr << "trajrt check-golden: " << golden.status() << "\n";
    return kExitUsage;
  }
  auto result = golden::check_golden(*model, *golden, kernels.empty() ? nullptr : kernels.c_str(), precision);
  if (!result.ok()) {
    std::cerr << "trajrt check-golden: " << result.status() << "\n";
    return kExitUsage;
  }
  if (!result->precision_note.empty()) std::cerr << "trajrt check-golden: " << result->precision_note << "\n";
  std::cout << (json ? result->to_json() + "\n" : result->to_text());
  return result->ok() ? kExitOk : kExitFailure;
}

}  // namespace

const Command kCheckGoldenCommand{"check-golden", "compare trajrt with a Trajectron++ golden file", run, print_help};

}  // namespace trajrt::cli
