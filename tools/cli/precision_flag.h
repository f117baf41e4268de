// --precision fp32|bf16: parsing the value and the one-line notice
// printed when bf16 was asked for but the kernel path runs fp32 (Predictor::precision_note).
// Used by predict, eval, bench and check-golden.
#pragma once

#include <string>

#include "trajrt/predictor.h"

namespace trajrt::cli {

// Parses `value` into *p; on a bad value prints "trajrt COMMAND: ..." to stderr, false.
bool parse_precision_flag(const char* command, const std::string& value, Precision* p);
// Prints the predictor's precision note, if any, to stderr once per call site's predictor.
void print_precision_note(const char* command, const Predictor& predictor);

}  // namespace trajrt::cli
