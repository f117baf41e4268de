#include "json_array.h"

#include <functional>
#include <limits>

namespace trajrt::golden {

Status flatten_json_array(const nlohmann::json& j, Array& out, const std::string& what) {
  out = Array{};
  if (j.is_null()) return Status::Ok();
  const nlohmann::json* level = &j;
  while (level->is_array()) {
    out.shape.push_back(static_cast<int>(level->size()));
    if (level->empty()) break;
    level = &(*level)[0];
  }
  std::function<Status(const nlohmann::json&, size_t)> walk = [&](const nlohmann::json& node, size_t depth) -> Status {
    if (depth == out.shape.size()) {
      if (node.is_null())
        out.data.push_back(std::numeric_limits<double>::quiet_NaN());
      else if (node.is_number())
        out.data.push_back(node.get<double>());
      else
        return Status::InvalidArgument(what + ": expected a number or null");
      return Status::Ok();
    }
    if (!node.is_array() || static_cast<int>(node.size()) != out.shape[depth])
      return Status::InvalidArgument(what + ": ragged array");
    for (const nlohmann::json& child : node) TRAJRT_RETURN_IF_ERROR(walk(child, depth + 1));
    return Status::Ok();
  };
  if (!out.shape.empty() && out.shape.back() == 0) return Status::Ok();
  return walk(j, 0);
}

}  // namespace trajrt::golden
