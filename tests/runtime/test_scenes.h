// Scenes for runtime tests: the ETH test split read from the raw tracker file.
#pragma once

#include <string>

#include "eth_ucy_reader.h"

namespace trajrt::testing {

inline std::string raw_eth_path() { return std::string(TRAJRT_SHARED_DIR) + "/trajectron/raw/eth/test/biwi_eth.txt"; }

inline data::OwnedScene eth_scene(data::Derivative d = data::Derivative::central) {
  auto s = data::read_eth_ucy(raw_eth_path(), d);
  if (!s.ok()) return data::OwnedScene{};
  return std::move(s).value();
}

}  // namespace trajrt::testing
