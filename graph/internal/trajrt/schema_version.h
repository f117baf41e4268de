// The one place the supported model-file schema version is defined.
// Bump together with schema/trajrt.fbs (see its header comment) and the
// converter's writer. Readers refuse every other version.
#pragma once

#include <cstdint>

namespace trajrt {

inline constexpr uint32_t kSchemaVersion = 2;

}  // namespace trajrt
