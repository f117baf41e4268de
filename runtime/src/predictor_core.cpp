#include "predictor_core.h"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <string>

#include "decoder_step0.h"
#include "precision_choice.h"
#include "prediction_writer.h"
#include "trajrt/dcheck.h"

namespace trajrt::detail {

namespace {

size_t aligned64(size_t bytes) { return (bytes + 63) / 64 * 64; }

}  // namespace

PredictorCore::~PredictorCore() { std::free(arena_); }

Status PredictorCore::check_supported(const Hyperparameters& h) {
  if (h.prediction_horizon < 1 || h.prediction_horizon > kMaxHorizon)
    return Status::Unsupported("prediction_horizon = " + std::to_string(h.prediction_horizon) + " (1.." +
                               std::to_string(kMaxHorizon) + " supported)");
  if (h.gmm_components != 1)
    return Status::Unsupported("GMM_components = " + std::to_string(h.gmm_components) + " (only 1 is supported)");
  return Status::Ok();
}

Status PredictorCore::check_agent_supported(const AgentModel& def) {
  if (def.edge_types.size() > kMaxEdgeTypes)
    return Status::Unsupported(def.node_type + ": " + std::to_string(def.edge_types.size()) +
                               " edge types; this runtime handles up to " + std::to_string(kMaxEdgeTypes));
  return Status::Ok();
}

Status PredictorCore::select_kernels(const char* kernel_path) {
  k = kernels::select_kernels(kernel_path);
  if (!k) return Status::Unsupported(std::string("kernel path '") + kernel_path + "' is not available on this CPU");
  return Status::Ok();
}

Status PredictorCore::prepare_agent(size_t ai, const AgentModel& def, const GraphDef& encoder, const Hyperparameters& h,
                                    size_t max_rows) {
  TRAJRT_DCHECK(ai < agents.size());
  AgentRuntime& ar = agents[ai];
  ar.def = &def;
  TRAJRT_RETURN_IF_ERROR(check_agent_supported(def));
  ar.unicycle = def.dynamics.kind == DynamicsKind::Unicycle;
  ar.linear = def.dynamics.kind == DynamicsKind::Linear;
  TRAJRT_DCHECK(!ar.unicycle || def.dynamics.initializer);  // the loader's Unicycle rule
  TRAJRT_RETURN_IF_ERROR(ar.encoder.prepare(encoder, max_rows, *k));
  if (ar.unicycle) TRAJRT_RETURN_IF_ERROR(ar.initializer.prepare(*def.dynamics.initializer, max_rows, *k));
  bind_encoder(ar, encoder, h);
  TRAJRT_RETURN_IF_ERROR(bind_decoder(ar, def));
  if (ar.unicycle) bind_initializer(ar);
  reserve_batch(ar, max_rows);
  return Status::Ok();
}

Status PredictorCore::prepare_decoders(const DecoderSetup& setup, const Hyperparameters& h) {
  auto created = WorkerPool::create(setup.threads, setup.spin_us);
  if (!created.ok()) return created.status();
  pool = std::move(*created);
  precision = choose_precision(setup.precision, *k, &precision_note);
  // The step-0 tables are built once and shared read-only by every rollout.
  const auto step0 = std::make_shared<const DecoderStep0>(build_decoder_step0(agents, *k));
  // So are the packed weights: the second and later rollouts read the first one's.
  rollouts.resize(static_cast<size_t>(setup.threads));
  for (DecoderRollout& r : rollouts)
    TRAJRT_RETURN_IF_ERROR(r.prepare(agents, step0, setup.tile_rows, h.prediction_horizon, *k, precision,
                                     &r == &rollouts[0] ? nullptr : &rollouts[0]));
  mode_order.assign(static_cast<size_t>(h.joint_modes()), 0);
  return Status::Ok();
}

Status PredictorCore::prepare_encoder_workers() { return encoder_workers.prepare(agents, pool->threads(), *k); }

template <class F>
void PredictorCore::for_each_region(F f) {
  for (AgentRuntime& ar : agents) {
    f(ar.encoder);
    f(ar.initializer);
  }
  encoder_workers.for_each_executor(f);
  for (DecoderRollout& r : rollouts) f(r);
}

Status PredictorCore::allocate_arena() {
  size_t total = 0;
  for_each_region([&](const auto& region) { total += aligned64(region.arena_bytes()); });
  arena_ = static_cast<unsigned char*>(std::aligned_alloc(64, std::max<size_t>(64, total)));
  if (!arena_) return Status::Internal("cannot allocate the " + std::to_string(total) + "-byte arena");
  std::memset(arena_, 0, total);
  arena_bytes_ = total;
  size_t at = 0;
  for_each_region([&](auto& region) {
    region.bind(arena_ + at);
    at += aligned64(region.arena_bytes());
  });
  return Status::Ok();
}

}  // namespace trajrt::detail
