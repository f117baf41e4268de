// Arithmetic precision of the decoder's recurrent product (PredictorOptions::precision).
//
// fp32 (the default) is the contract the goldens hold. bf16 is opt-in: the decoder step's
// W_hh·h runs on bf16 weights (rounded once, at create) and the hidden state rounded to
// bf16 as that product's input only, with fp32 accumulation (VDPBF16PS); the gates, the
// cell update, the GMM heads and the dynamics stay fp32. Its error against the goldens
// and the ETH/UCY metrics is in docs/results/bf16.md.
#pragma once

#include <string>

#include "trajrt/export.h"

namespace trajrt {

enum class Precision { fp32, bf16 };

// "fp32" or "bf16" (the CLI's --precision values and the JSON "precision" key).
TRAJRT_API const char* precision_name(Precision p);
// Parses a precision_name(); false (p unchanged) for anything else.
TRAJRT_API bool parse_precision(const std::string& name, Precision* p);

}  // namespace trajrt
