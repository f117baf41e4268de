// trajrt eval --model M.trajrt --data DIR_OR_FILE [--derivative central|causal]
//             [--metrics ml,bo20,kde] [--seed S] [--csv FILE] [--json]
// The ETH/UCY evaluation of Trajectron++ (tools/eval/evaluation.h). Others script
// against the --json output: keep it stable.
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "arg_parser.h"
#include "commands.h"
#include "datasets.h"
#include "eth_ucy_reader.h"
#include "eval_json.h"
#include "evaluation.h"
#include "precision_flag.h"
#include "trajectron_pickle_reader.h"

namespace trajrt::cli {
namespace {

std::atomic<bool> g_stop{false};
void on_interrupt(int) { g_stop = true; }

void print_help(std::ostream& os) {
  os << "usage: trajrt eval --model M.trajrt --data DIR_OR_FILE [--derivative central|causal]\n"
        "                   [--metrics ml,bo20,kde] [--seed S] [--csv FILE] [--prune-mass EPS]\n"
        "                   [--prune-topk K] [--precision fp32|bf16] [--json]\n"
        "\n"
        "Evaluates a model on ETH/UCY test data as Trajectron++'s evaluate.py does: every\n"
        "node-timestep with >= 7 history and >= 12 future steps; ML ADE/FDE from the grid-search\n"
        "mode of the 25-component mixture (and mlz: the argmax-z path), best-of-20 ADE/FDE, and\n"
        "KDE NLL from 2000 samples. Prints a Markdown table with standard errors.\n"
        "\n"
        "  --model M        the model; with several data sets, '{dataset}' in M is replaced by\n"
        "                   each one's name (e.g. build/models/{dataset}_attention_radius_3.trajrt)\n"
        "  --data D         a raw tracker file, a folder of them (e.g. raw/univ/test), or the raw\n"
        "                   root holding eth, hotel, univ, zara1, zara2 (all five and their average);\n"
        "                   or Trajectron++'s processed environment X_test.pkl (all its scenes), or\n"
        "                   a folder holding eth_test.pkl ... zara2_test.pkl\n"
        "  --derivative D   raw files (required for them): central (what the released weights\n"
        "                   expect) or causal; a .pkl carries its velocities and accelerations\n"
        "  --metrics LIST   any of ml,bo20,kde (default all three)\n"
        "  --seed S         sampling seed (default 0); results are reproducible per seed\n"
        "  --csv FILE       also write the table as CSV\n"
        "  --prune-mass E   decode only the latent modes holding 1 - E of p(z|x) (ML mixture and\n"
        "                   the samples' z draws); adds \"kept_modes_mean\" to the JSON\n"
        "  --prune-topk K   decode at most the K most probable latent modes\n"
        "  --precision P    fp32 (default) or bf16: the decoder's recurrent product in bf16\n"
        "                   (docs/results/bf16.md); the JSON then adds \"precision\", the one that ran\n"
        "  --json           last line: {\"ml_ade\", \"ml_fde\", \"mlz_ade\", \"mlz_fde\", \"bo20_ade\",\n"
        "                   \"bo20_fde\", \"kde_nll\" (those asked for), \"<key>_se\", \"n\"}; with several\n"
        "                   data sets the keys hold their average and \"datasets\" each one\n"
        "  --help           show this help\n"
        "\n"
        "A progress bar goes to stderr when it is a terminal. Ctrl-C stops after the current\n"
        "timestep and reports what was evaluated (exit status 130).\n";
}

std::string fmt(double v, int prec = 4) {
  if (std::isnan(v)) return "nan";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", prec, v);
  return b;
}

void progress_bar(size_t done, size_t total) {
  if (!isatty(STDERR_FILENO) || total == 0) return;
  const int width = 40, filled = static_cast<int>(width * done / total);
  std::fprintf(stderr, "\r[%.*s%*s] %3zu%%", filled, "########################################", width - filled, "",
               100 * done / total);
  std::fflush(stderr);
}

constexpr UsageErrors kUsageErrors{{"unexpected argument '{arg}'", true}, {}, {}, {"{arg} needs a value"}};

int run(int argc, char** argv) {
  std::string model_arg, data_arg, derivative_arg, metrics_arg = "ml,bo20,kde", csv_path, precision_arg = "fp32";
  uint64_t seed = 0;
  double prune_mass = 0;
  long prune_topk = 0;
  bool json = false;
  ArgParser args("eval", print_help, kUsageErrors);
  args.flag("--json", json);
  args.text("--model", model_arg);
  args.text("--data", data_arg);
  args.text("--derivative", derivative_arg);
  args.text("--metrics", metrics_arg);
  args.text("--csv", csv_path);
  args.text("--precision", precision_arg);
  args.unsigned_integer("--seed", seed, "{arg} needs a non-negative integer");
  args.fraction("--prune-mass", prune_mass, "{arg} needs a number in [0, 1)");
  args.integer("--prune-topk", prune_topk, 0, std::numeric_limits<int>::max(), "{arg} needs a count");
  if (auto exit = args.parse(argc, argv)) return *exit;
  if (model_arg.empty() || data_arg.empty()) {
    std::cerr << "trajrt eval: --model and --data are required\n";
    return kExitUsage;
  }
  eval::EvalOptions options;
  options.seed = seed;
  options.prune_mass = prune_mass;
  options.prune_topk = static_cast<int>(prune_topk);
  if (!parse_precision_flag("eval", precision_arg, &options.precision)) return kExitUsage;
  options.ml = options.bo20 = options.kde = false;
  {
    std::stringstream ss(metrics_arg);
    std::string m;
    while (std::getline(ss, m, ',')) {
      if (m == "ml")
        options.ml = true;
      else if (m == "bo20")
        options.bo20 = true;
      else if (m == "kde")
        options.kde = true;
      else {
        std::cerr << "trajrt eval: unknown metric '" << m << "' (ml, bo20, kde)\n";
        return kExitUsage;
      }
    }
  }
  const eval::Columns columns = eval::columns_of(options);
  std::string error;
  const std::vector<eval::Dataset> datasets = eval::find_datasets(data_arg, error);
  if (datasets.empty()) {
    std::cerr << "trajrt eval: " << error << "\n";
    return kExitUsage;
  }
  // Raw files need the derivative; a pickle holds the one process_data.py computed.
  const bool any_raw = std::any_of(datasets.begin(), datasets.end(), [](const eval::Dataset& d) { return !d.pickle; });
  if (!any_raw && !derivative_arg.empty()) {
    std::cerr << "trajrt eval: --derivative applies to raw ETH/UCY files; a Trajectron++ pickle carries its "
                 "velocities and accelerations\n";
    return kExitUsage;
  }
  if (any_raw && derivative_arg.empty()) {
    std::cerr << "trajrt eval: --derivative is required for raw ETH/UCY files\n";
    return kExitUsage;
  }
  data::Derivative derivative = data::Derivative::central;
  if (any_raw && !data::parse_derivative(derivative_arg, derivative)) {
    std::cerr << "trajrt eval: --derivative must be central or causal\n";
    return kExitUsage;
  }

  std::signal(SIGINT, on_interrupt);
  std::vector<eval::EvalResult> results;
  for (const eval::Dataset& ds : datasets) {
    std::string model_path = model_arg;
    if (auto at = model_path.find("{dataset}"); at != std::string::npos) model_path.replace(at, 9, ds.name);
    auto model = Model::load(model_path);
    if (!model.ok()) {
      std::cerr << "trajrt eval: " << model.status() << "\n";
      return kExitUsage;
    }
    eval::EvalResult result;
    if (Status s = eval::evaluate_dataset(*model, ds, derivative, options, result, progress_bar, &g_stop); !s.ok()) {
      std::cerr << "\ntrajrt eval: " << ds.name << ": " << s << "\n";
      return kExitUsage;
    }
    if (isatty(STDERR_FILENO)) std::fprintf(stderr, "\r%*s\r", 60, "");
    for (const std::string& w : result.warnings) std::cerr << "trajrt eval: warning: " << ds.name << ": " << w << "\n";
    if (results.empty() && !result.precision_note.empty())
      std::cerr << "trajrt eval: " << result.precision_note << "\n";
    results.push_back(std::move(result));
    if (g_stop) break;
  }

  // Markdown table: one column per data set (+ their average when there are several).
  struct Row {
    const char* label;
    eval::MetricStats eval::EvalResult::*field;
    bool shown;
  };
  const Row rows[] = {{"ML ADE", &eval::EvalResult::ml_ade, columns.ml},
                      {"ML FDE", &eval::EvalResult::ml_fde, columns.ml},
                      {"ML ADE (argmax z)", &eval::EvalResult::mlz_ade, columns.ml},
                      {"ML FDE (argmax z)", &eval::EvalResult::mlz_fde, columns.ml},
                      {"best-of-20 ADE", &eval::EvalResult::bo20_ade, columns.bo20},
                      {"best-of-20 FDE", &eval::EvalResult::bo20_fde, columns.bo20},
                      {"KDE NLL", &eval::EvalResult::kde_nll, columns.kde}};
  const bool several = results.size() > 1;
  std::ostringstream md, csv;
  md << "| metric |";
  csv << "metric";
  for (const auto& r : results) md << " " << r.name << " |", csv << "," << r.name << "," << r.name << "_se";
  if (several) md << " average |", csv << ",average";
  md << "\n|---|";
  for (size_t i = 0; i < results.size() + (several ? 1 : 0); ++i) md << "---|";
  md << "\n";
  csv << "\n";
  for (const Row& row : rows) {
    if (!row.shown) continue;
    md << "| " << row.label << " |";
    csv << row.label;
    double avg = 0;
    for (const auto& r : results) {
      const eval::MetricStats& m = r.*(row.field);
      md << " " << fmt(m.mean()) << " ± " << fmt(m.standard_error()) << " |";
      csv << "," << fmt(m.mean(), 6) << "," << fmt(m.standard_error(), 6);
      avg += m.mean() / static_cast<double>(results.size());
    }
    if (several) md << " " << fmt(avg) << " |", csv << "," << fmt(avg, 6);
    md << "\n";
    csv << "\n";
  }
  md << "| node-timesteps |";
  csv << "n";
  size_t total_n = 0;
  for (const auto& r : results) md << " " << r.n << " |", csv << "," << r.n << ",", total_n += r.n;
  if (several) md << " " << total_n << " |", csv << "," << total_n;
  md << "\n";
  csv << "\n";
  std::cout << md.str();
  if (!csv_path.empty()) {
    std::ofstream f(csv_path);
    f << csv.str();
    if (!f) std::cerr << "trajrt eval: cannot write " << csv_path << "\n";
  }
  if (json) {
    nlohmann::ordered_json j;
    if (!several) {
      j = eval::to_json(results[0], columns);
    } else {
      nlohmann::ordered_json per;
      for (const auto& r : results) per[r.name] = eval::to_json(r, columns);
      j = nlohmann::ordered_json::object();
      // Averages of the per-data-set means (as the paper's table); their standard errors combine.
      for (auto it = per[results[0].name].begin(); it != per[results[0].name].end(); ++it) {
        const std::string key = it.key();
        if (!it.value().is_number()) continue;  // e.g. the kept-modes histogram: per data set only
        double sum = 0, sum_sq = 0;
        for (const auto& r : results) {
          const double v = per[r.name][key].get<double>();
          sum += v;
          sum_sq += v * v;
        }
        const double k = static_cast<double>(results.size());
        if (key == "n")
          j[key] = total_n;
        else if (key.size() > 3 && key.compare(key.size() - 3, 3, "_se") == 0)
          j[key] = std::sqrt(sum_sq) / k;
        else
          j[key] = sum / k;
      }
      j["datasets"] = per;
    }
    // Only when bf16 was asked for: fp32's JSON stays as scripts read it ("n" last).
    if (options.precision != Precision::fp32) j["precision"] = precision_name(results[0].precision);
    std::cout << j.dump() << "\n";
  }
  if (g_stop) {
    std::cerr << "trajrt eval: interrupted; the table covers what was evaluated\n";
    return 130;
  }
  return kExitOk;
}

}  // namespace

const Command kEvalCommand{"eval", "ETH/UCY evaluation: ML, best-of-20, KDE NLL", run, print_help};

}  // namespace trajrt::cli
