// Semantic validation of a verified trajrt::fb::Model (internal to graph/).
//
// Precondition: the buffer passed flatbuffers::Verifier, so every accessor is
// in bounds; this checks meaning, not structure. Returns the first problem as
// corrupt_model (inconsistent content) or unsupported (unknown enum values),
// with a message naming the tensor, op, value or field.
//
// Rules: buffers 64-byte aligned relative to `file_start`; tensors: buffer
// index in range, dims >= 0, fp32, bytes == product(shape)*4, unique names;
// environment: dt > 0, per node type state/mean/std of equal length, std
// finite and > 0, radii finite and > 0 between known types; hyperparameters
// in range; agents: known types, edge types between known node types; every
// graph: value indices in range, inputs available before use, outputs
// written once, params in range and not training-only, param count/shapes
// and value shapes consistent with the op kind and attrs (each kind's check in
// ops/src/<kind>_op.cpp), the roles the
// graph must produce present. Value dims must be static: a dynamic dim (-1)
// is refused.
#pragma once

#include <cstddef>
#include <cstdint>

#include "trajrt/status.h"

namespace trajrt {
namespace fb {
struct Model;
}

Status validate_model(const fb::Model& model, const uint8_t* file_start, size_t file_size);

}  // namespace trajrt
