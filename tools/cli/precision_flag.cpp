#include "precision_flag.h"

#include <iostream>

namespace trajrt::cli {

bool parse_precision_flag(const char* command, const std::string& value, Precision* p) {
  if (parse_precision(value, p)) return true;
  std::cerr << "trajrt " << command << ": --precision must be fp32 or bf16, got '" << value << "'\n";
  return false;
}

void print_precision_note(const char* command, const Predictor& predictor) {
  if (!predictor.precision_note().empty())
    std::cerr << "trajrt " << command << ": " << predictor.precision_note() << "\n";
}

}  // namespace trajrt::cli
