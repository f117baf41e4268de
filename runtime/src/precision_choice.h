// The precision a predictor runs at: the one asked for, or fp32 (with a one-line note
// saying why) when the kernel path has no bf16 product (KernelTable::linear_packed_bf16:
// "avx512" on CPUs with avx512_bf16, and "scalar", its bit-exact emulation).
#pragma once

#include <string>

#include "trajrt/kernels/kernel_table.h"
#include "trajrt/precision.h"

namespace trajrt {

// *note: empty, or the line the CLI prints on stderr. Allocates only the note.
Precision choose_precision(Precision requested, const kernels::KernelTable& k, std::string* note);

}  // namespace trajrt
