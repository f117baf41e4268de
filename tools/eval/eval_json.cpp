#include "eval_json.h"

#include <string>
#include <vector>

namespace trajrt::eval {

Columns columns_of(const EvalOptions& o) { return {o.ml, o.bo20, o.kde, o.prune_mass > 0 || o.prune_topk > 0}; }

double kept_mean(const EvalResult& r) {
  double sum = 0, n = 0;
  for (size_t k = 0; k < r.kept_modes_histogram.size(); ++k)
    sum += static_cast<double>(k * r.kept_modes_histogram[k]), n += static_cast<double>(r.kept_modes_histogram[k]);
  return n > 0 ? sum / n : 0.0;
}

nlohmann::ordered_json to_json(const EvalResult& r, const Columns& c) {
  nlohmann::ordered_json j;
  auto put = [&](const char* key, const MetricStats& m) {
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

}  // namespace trajrt::eval
