// FieldTable: the max-error bookkeeping of a golden check, per compared field (its
// tolerance, largest error, where it was, how many values), shared by the offline and
// online checkers.
#pragma once

#include <cmath>
#include <initializer_list>
#include <string>
#include <utility>
#include <vector>

#include "golden_check.h"
#include "golden_file.h"
#include "trajrt/prediction.h"

namespace trajrt::golden {

class FieldTable {
 public:
  // Fields listed here report in this order with these tolerances; others get tolerance 0.
  explicit FieldTable(std::initializer_list<std::pair<const char*, double>> order) {
    for (auto [name, tol] : order) add(name, tol);
  }
  FieldResult& add(const std::string& name, double tolerance) {
    for (auto& f : fields_)
      if (f.name == name) return f;
    FieldResult f;
    f.name = name;
    f.tolerance = tolerance;
    fields_.push_back(f);
    return fields_.back();
  }
  // Records |ours - ref| / scale. NaN must pair with NaN: a NaN on one side only counts
  // as an infinite error.
  void compare(const std::string& field, double ours, double ref, const std::string& where, double scale = 1.0) {
    FieldResult& f = add(field, 0);
    double err;
    if (std::isnan(ref) || std::isnan(ours))
      err = (std::isnan(ref) && std::isnan(ours)) ? 0.0 : INFINITY;
    else
      err = std::fabs(ours - ref) / scale;
    ++f.compared;
    f.errors.push_back(err);
    if (err > f.max_error || f.worst_case.empty()) {
      if (err > f.max_error) f.max_error = err;
      f.worst_case = where;
    }
  }
  // A yes/no comparison: each mismatch adds 1 to the field's error.
  void count_mismatch(const std::string& field, bool mismatch, const std::string& where) {
    FieldResult& f = add(field, 0);
    ++f.compared;
    if (mismatch) {
      f.max_error += 1;
      if (f.worst_case.empty()) f.worst_case = where;
    }
  }
  // The fields that compared anything, in order.
  std::vector<FieldResult> take() const {
    std::vector<FieldResult> out;
    for (const auto& f : fields_)
      if (f.compared) out.push_back(f);
    return out;
  }

 private:
  std::vector<FieldResult> fields_;
};

// The most-likely path and every mode of prediction `slot` against `ml` [PH][2] and `modes`
// [K^N][PH][2], into fields "ml" + suffix and "modes" + suffix (offline and online checkers).
inline void compare_paths(FieldTable& fields, const Prediction& pred, size_t slot, const Array& ml, const Array& modes,
                          const std::string& suffix, const std::string& where) {
  const size_t K = static_cast<size_t>(pred.num_modes()), PH = static_cast<size_t>(pred.horizon());
  for (size_t k = 0; k < ml.data.size() && k < PH * 2; ++k)
    fields.compare("ml" + suffix, pred.most_likely(slot)[k], ml.data[k], where);
  for (size_t k = 0; k < modes.data.size() && k < K * PH * 2; ++k)
    fields.compare("modes" + suffix, pred.mode(slot, static_cast<int>(k / (PH * 2)))[k % (PH * 2)], modes.data[k],
                   where);
}

}  // namespace trajrt::golden
