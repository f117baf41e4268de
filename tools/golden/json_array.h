// Golden files store tensors as nested JSON arrays of numbers, null meaning NaN.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "golden_file.h"
#include "trajrt/status.h"

namespace trajrt::golden {

// Flattens a nested JSON array of numbers (null = NaN) into `out` and records its shape.
// JSON null gives an empty Array; ragged arrays and non-numbers are an error naming `what`.
Status flatten_json_array(const nlohmann::json& j, Array& out, const std::string& what);

}  // namespace trajrt::golden
