// trajrt eval --model M.trajrt --data DIR_OR_FILE --derivative central|causal
//             [--metrics ml,bo20,kde] [--seed S] [--csv FILE] [--json]
// The ETH/UCY evaluation of Trajectron++ (tools/eval/evaluation.h). Others script
// against the --json output: keep it stable.
#include <unistd.h>

#include <atomic>
#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "commands.h"
#include "eth_ucy_reader.h"
#include "evaluation.h"

namespace trajrt::cli {
namespace {

std::atomic<bool> g_stop{false};
void on_interrupt(int) { g_stop = true; }

void print_help(std::ostream& os) {
  os << "usage: trajrt eval --model M.trajrt --data DIR_OR_FILE --derivative central|causal\n"
        "                   [--metrics ml,bo20,kde] [--seed S] [--csv FILE] [--prune-mass EPS]\n"
        "                   [--prune-topk K] [--json]\n"
        "\n"
        "Evaluates a model on raw ETH/UCY test data as Trajectron++'s evaluate.py does: every\n"
        "node-timestep with >= 7 history and >= 12 future steps; ML ADE/FDE from the grid-search\n"
        "mode of the 25-component mixture (and mlz: the argmax-z path), best-of-20 ADE/FDE, and\n"
        "KDE NLL from 2000 samples. Prints a Markdown table with standard errors.\n"
        "\n"
        "  --model M        the model; with several data sets, '{dataset}' in M is replaced by\n"
        "                   each one's name (e.g. build/models/{dataset}_attention_radius_3.trajrt)\n"
        "  --data D         a raw tracker file, a folder of them (e.g. raw/univ/test), or the raw\n"
        "                   root holding eth, hotel, univ, zara1, zara2 (all five and their average)\n"
        "  --derivative D   central (what the released weights expect) or causal\n"
        "  --metrics LIST   any of ml,bo20,kde (default all three)\n"
        "  --seed S         sampling seed (default 0); results are reproducible per seed\n"
        "  --csv FILE       also write the table as CSV\n"
        "  --prune-mass E   decode only the latent modes holding 1 - E of p(z|x) (ML mixture and\n"
        "                   the samples' z draws); adds \"kept_modes_mean\" to the JSON\n"
        "  --prune-topk K   decode at most the K most probable latent modes\n"
        "  --json           last line: {\"ml_ade\", \"ml_fde\", \"mlz_ade\", \"mlz_fde\", \"bo20_ade\",\n"
        "                   \"bo20_fde\", \"kde_nll\" (those asked for), \"<key>_se\", \"n\"}; with several\n"
        "                   data sets the keys hold their average and \"datasets\" each one\n"
        "  --help           show this help\n"
        "\n"
        "A progress bar goes to stderr when it is a terminal. Ctrl-C stops after the current\n"
        "timestep and reports what was evaluated (exit status 130).\n";
}

struct Columns {
  bool ml, bo20, kde, pruned;
};

double kept_mean(const eval::EvalResult& r) {
  double sum = 0, n = 0;
  for (size_t k = 0; k < r.kept_modes_histogram.size(); ++k)
    sum += static_cast<double>(k * r.kept_modes_histogram[k]), n += static_cast<double>(r.kept_modes_histogram[k]);
  return n > 0 ? sum / n : 0.0;
}

nlohmann::ordered_json to_json(const eval::EvalResult& r, const Columns& c) {
  nlohmann::ordered_json j;
  auto put = [&](const char* key, const eval::MetricStats& m) {
    j[key] = m.mean();
    j[std::string(key) + "_se"] = m.standard_error();
  };
  if (c.ml) put("ml_ade", r.ml_ade), put("ml_fde", r.ml_fde), put("mlz_ade", r.mlz_ade), put("mlz_fde", r.mlz_fde);
  if (c.bo20) put("bo20_ade", r.bo20_ade), put("bo20_fde", r.bo20_fde);
  if (c.kde) put("kde_nll", r.kde_nll);
  if (c.pruned && c.ml) {
    j["kept_modes_mean"] = kept_mean(r);
    size_t last = 0;
    for (size_t k = 0; k < r.kept_modes_histogram.size(); ++k)
      if (r.kept_modes_histogram[k]) last = k;
    j["kept_modes_histogram"] = std::vector<size_t>(r.kept_modes_histogram.begin(),
                                                    r.kept_modes_histogram.begin() + static_cast<long>(last) + 1);
  }
  j["n"] = r.n;
  return j;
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

int run(int argc, char** argv) {
  std::string model_arg, data_arg, derivative_arg, metrics_arg = "ml,bo20,kde", csv_path;
  uint64_t seed = 0;
  double prune_mass = 0;
  long prune_topk = 0;
  bool json = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> const char* { return i + 1 < argc ? argv[++i] : nullptr; };
    if (arg == "--help" || arg == "-h") {
      print_help(std::cout);
      return kExitOk;
    } else if (arg == "--json") {
      json = true;
    } else if (arg == "--model" || arg == "--data" || arg == "--derivative" || arg == "--metrics" ||
               arg == "--seed" || arg == "--csv" || arg == "--prune-mass" || arg == "--prune-topk") {
      const char* v = value();
      if (!v) {
        std::cerr << "trajrt eval: " << arg << " needs a value\n";
        return kExitUsage;
      }
      if (arg == "--model") model_arg = v;
      else if (arg == "--data") data_arg = v;
      else if (arg == "--derivative") derivative_arg = v;
      else if (arg == "--metrics") metrics_arg = v;
      else if (arg == "--csv") csv_path = v;
      else if (arg == "--prune-mass" || arg == "--prune-topk") {
        char* end = nullptr;
        const double x = std::strtod(v, &end);
        const bool mass = arg == "--prune-mass";
        if (!end || *end || end == v || x < 0 || (mass ? x >= 1 : x != std::floor(x))) {
          std::cerr << "trajrt eval: " << arg << (mass ? " needs a number in [0, 1)\n" : " needs a count\n");
          return kExitUsage;
        }
        if (mass) prune_mass = x;
        else prune_topk = static_cast<long>(x);
      } else {
        char* end = nullptr;
        seed = std::strtoull(v, &end, 10);
        if (!end || *end || end == v) {
          std::cerr << "trajrt eval: --seed needs a non-negative integer\n";
          return kExitUsage;
        }
      }
    } else {
      std::cerr << "trajrt eval: unexpected argument '" << arg << "'\n";
      print_help(std::cerr);
      return kExitUsage;
    }
  }
  if (model_arg.empty() || data_arg.empty() || derivative_arg.empty()) {
    std::cerr << "trajrt eval: --model, --data and --derivative are required\n";
    return kExitUsage;
  }
  data::Derivative derivative;
  if (!data::parse_derivative(derivative_arg, derivative)) {
    std::cerr << "trajrt eval: --derivative must be central or causal\n";
    return kExitUsage;
  }
  eval::EvalOptions options;
  options.seed = seed;
  options.prune_mass = prune_mass;
  options.prune_topk = static_cast<int>(prune_topk);
  options.ml = options.bo20 = options.kde = false;
  {
    std::stringstream ss(metrics_arg);
    std::string m;
    while (std::getline(ss, m, ',')) {
      if (m == "ml") options.ml = true;
      else if (m == "bo20") options.bo20 = true;
      else if (m == "kde") options.kde = true;
      else {
        std::cerr << "trajrt eval: unknown metric '" << m << "' (ml, bo20, kde)\n";
        return kExitUsage;
      }
    }
  }
  const Columns columns{options.ml, options.bo20, options.kde, prune_mass > 0 || prune_topk > 0};
  std::string error;
  const std::vector<data::EthUcyDataset> datasets = data::find_eth_ucy_datasets(data_arg, error);
  if (datasets.empty()) {
    std::cerr << "trajrt eval: " << error << "\n";
    return kExitUsage;
  }

  std::signal(SIGINT, on_interrupt);
  std::vector<eval::EvalResult> results;
  for (const data::EthUcyDataset& ds : datasets) {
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
      j = to_json(results[0], columns);
    } else {
      nlohmann::ordered_json per;
      for (const auto& r : results) per[r.name] = to_json(r, columns);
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
        if (key == "n") j[key] = total_n;
        else if (key.size() > 3 && key.compare(key.size() - 3, 3, "_se") == 0) j[key] = std::sqrt(sum_sq) / k;
        else j[key] = sum / k;
      }
      j["datasets"] = per;
    }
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
