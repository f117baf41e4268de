// The ETH/UCY evaluation (tools/eval/evaluation.h) for trajrt.dask: an Evaluator
// holds one model's predictor and a data set's scenes and evaluates any list of
// (scene index, timestep) pairs into per-node-timestep records; reduce() adds
// records in (scene, timestep, node) order, which is exactly the order
// `trajrt eval` adds them, so the sums are bit-identical to the single-process run.
#pragma once

#include <pybind11/pybind11.h>

namespace trajrt::python {

void bind_evaluator(pybind11::module_& m);

}  // namespace trajrt::python
