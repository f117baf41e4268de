// Precision names, and the precision a predictor runs at on a given kernel path.
#include "trajrt/precision.h"

#include "precision_choice.h"

namespace trajrt {

const char* precision_name(Precision p) { return p == Precision::bf16 ? "bf16" : "fp32"; }

bool parse_precision(const std::string& name, Precision* p) {
  if (name == "fp32")
    *p = Precision::fp32;
  else if (name == "bf16")
    *p = Precision::bf16;
  else
    return false;
  return true;
}

Precision choose_precision(Precision requested, const kernels::KernelTable& k, std::string* note) {
  note->clear();
  if (requested == Precision::fp32 || k.linear_packed_bf16) return requested;
  *note = std::string("precision bf16: kernel path '") + k.name +
          "' has no bf16 product (it needs avx512_bf16); running fp32";
  return Precision::fp32;
}

}  // namespace trajrt
