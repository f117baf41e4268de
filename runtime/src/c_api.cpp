// The C API (trajrt/trajrt.h) over the C++ one. Every entry point catches
// everything: no exception crosses into C.
#include "trajrt/trajrt.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <memory>
#include <new>
#include <string>
#include <type_traits>
#include <vector>

#include "exception_status.h"
#include "shared_options.h"
#include "trajrt/model_graph.h"
#include "trajrt/online_predictor.h"
#include "trajrt/predictor.h"
#include "trajrt/version.h"

// The C structs the accessors copy into have the C++ structs' layout.
static_assert(sizeof(trajrt_gaussian2) == sizeof(trajrt::Gaussian2), "Gaussian2 layout");
static_assert(sizeof(trajrt_control_gaussian) == sizeof(trajrt::ControlGaussian), "ControlGaussian layout");
static_assert(sizeof(trajrt_mixture_component) == sizeof(trajrt::MixtureComponent), "MixtureComponent layout");
static_assert(std::is_trivially_copyable_v<trajrt::MixtureComponent>, "MixtureComponent is copied bytewise");
static_assert(static_cast<int>(TRAJRT_INTERNAL) == static_cast<int>(trajrt::StatusCode::internal),
              "trajrt_status mirrors trajrt::StatusCode");
static_assert(static_cast<int>(TRAJRT_CAPACITY_EXCEEDED) == static_cast<int>(trajrt::StatusCode::capacity_exceeded),
              "trajrt_status mirrors trajrt::StatusCode");
static_assert(static_cast<int>(TRAJRT_CORRUPT_MODEL) == static_cast<int>(trajrt::StatusCode::corrupt_model),
              "trajrt_status mirrors trajrt::StatusCode");

struct trajrt_model {
  std::shared_ptr<const trajrt::Model> model;
};

// What the trajrt_*_get_* accessors read, the same for both predictor kinds: the outputs
// of the last successful predict, or nothing (`valid` false) from the start of each
// predict until it succeeds, so a rejected call never leaves stale outputs readable.
struct trajrt_outputs {
  trajrt::Prediction out;
  bool valid = false;
  trajrt::PredictRequest last_request;  // what the outputs hold (only_agents cleared)
  std::vector<size_t> only_agents;      // capacity max_agents: the request converts into it
  std::vector<int> condition_size;      // per model agent type
  std::string last_error;
};

struct trajrt_predictor {
  std::shared_ptr<const trajrt::Model> model;
  std::unique_ptr<trajrt::Predictor> predictor;
  trajrt_outputs outputs;
  std::vector<trajrt::AgentTrack> tracks;  // capacity max_agents: predict converts into it
};

struct trajrt_online_predictor {
  std::shared_ptr<const trajrt::Model> model;
  std::unique_ptr<trajrt::OnlinePredictor> online;
  trajrt_outputs outputs;
  std::vector<trajrt::FrameAgent> frame;  // capacity max_agents: step converts into it
};

namespace {

using trajrt::Status;

trajrt_status to_c(trajrt::StatusCode code) { return static_cast<trajrt_status>(static_cast<int>(code)); }

// Runs `body` (returning Status); an exception, from the body or from building its
// message, becomes TRAJRT_INTERNAL (exception_status.h).
template <typename F>
Status guarded(F&& body) noexcept {
  try {
    return body();
  } catch (...) {
    return trajrt::detail::current_exception_status("trajrt C API");
  }
}

// Copies the status text into the caller's buffer ("" on success); never throws.
trajrt_status report(const Status& s, char* error, size_t error_size) noexcept {
  if (error && error_size > 0) {
    error[0] = '\0';
    if (!s.ok()) {
      const char* text = s.message().empty() ? trajrt::status_code_name(s.code()) : nullptr;
      std::string full;
      try {
        if (!text) full = s.to_string();
      } catch (...) {  // out of memory for the "code: message" form: the message alone
      }
      if (!text) text = full.empty() ? s.message().c_str() : full.c_str();
      const size_t n = std::min(std::strlen(text), error_size - 1);
      std::memcpy(error, text, n);
      error[n] = '\0';
    }
  }
  return to_c(s.code());
}

// A call on a predictor's outputs: records the message (cleared on success).
template <typename F>
trajrt_status on_outputs(trajrt_outputs* o, F&& body) noexcept {
  if (!o) return TRAJRT_INVALID_ARGUMENT;
  Status s = guarded(body);
  try {
    if (s.ok())
      o->last_error.clear();
    else
      o->last_error = s.message().empty() ? std::string(trajrt::status_code_name(s.code())) : s.message();
  } catch (...) {
    o->last_error.clear();  // clear() never allocates
  }
  return to_c(s.code());
}

trajrt_outputs* outputs_of(trajrt_predictor* p) { return p ? &p->outputs : nullptr; }
trajrt_outputs* outputs_of(trajrt_online_predictor* p) { return p ? &p->outputs : nullptr; }
const trajrt_outputs* outputs_of(const trajrt_predictor* p) { return p ? &p->outputs : nullptr; }
const trajrt_outputs* outputs_of(const trajrt_online_predictor* p) { return p ? &p->outputs : nullptr; }

// The outputs a handle is created with: nothing predicted yet.
void init_outputs(trajrt_outputs& o, trajrt::Prediction out, const trajrt::Model& model, size_t max_agents) {
  o.out = std::move(out);
  o.valid = false;
  o.only_agents.resize(max_agents);
  for (const trajrt::AgentModel& agent : model.graph().agents)
    o.condition_size.push_back(trajrt::condition_size(agent));
  o.last_error.reserve(256);
}

// Converts the C request; only_agents is copied into o.only_agents (capacity max_agents).
Status to_request(const trajrt_predict_request* request, trajrt_outputs& o, trajrt::PredictRequest& r) {
  if (!request) return {};
  r.most_likely = request->most_likely != 0;
  r.all_modes = request->all_modes != 0;
  r.most_likely_distribution = request->most_likely_distribution != 0;
  r.full_distribution = request->full_distribution != 0;
  r.num_samples = request->num_samples;
  r.seed = request->seed;
  r.keep_condition = request->keep_condition != 0;
  r.deadline_us = request->deadline_us;
  if (request->num_only_agents > 0) {
    if (!request->only_agents) return Status::InvalidArgument("trajrt_predict: request.only_agents is NULL");
    if (request->num_only_agents > o.only_agents.size())
      return Status::CapacityExceeded("request.only_agents lists " + std::to_string(request->num_only_agents) +
                                      " agents, more than max_agents");
    for (uint32_t i = 0; i < request->num_only_agents; ++i) o.only_agents[i] = request->only_agents[i];
    r.only_agents = o.only_agents.data();
    r.num_only_agents = request->num_only_agents;
  }
  return {};
}

// A predict on either kind: the previous outputs are invalid from here until `run`
// (converting the inputs, then predicting into o.out) succeeds.
template <typename Run>
Status predict_into(trajrt_outputs& o, const trajrt_predict_request* request, Run&& run) {
  o.valid = false;
  o.last_request = trajrt::PredictRequest{};
  trajrt::PredictRequest r;
  TRAJRT_RETURN_IF_ERROR(to_request(request, o, r));
  TRAJRT_RETURN_IF_ERROR(run(r));
  r.only_agents = nullptr;
  r.num_only_agents = 0;
  o.last_request = r;
  o.valid = true;
  return {};
}

Status check_agent(const trajrt_outputs& o, uint32_t a) {
  if (!o.valid)
    return Status::InvalidArgument("no outputs: the last predict on this predictor failed, or there was none");
  if (a >= o.out.num_agents())
    return Status::InvalidArgument("agent " + std::to_string(a) + " out of range: the last predict has " +
                                   std::to_string(o.out.num_agents()) + " agents");
  return {};
}

Status check_capacity(size_t capacity, size_t needed, const char* what) {
  if (capacity < needed)
    return Status::InvalidArgument(std::string(what) + ": the buffer holds " + std::to_string(capacity) +
                                   " elements, " + std::to_string(needed) + " needed");
  return {};
}

Status check_requested(bool requested, const char* what, const char* flag) {
  if (!requested)
    return Status::InvalidArgument(std::string(what) + ": the last predict did not request it (" + flag + ")");
  return {};
}

Status check_mode(const trajrt_outputs& o, int32_t k) {
  if (k < 0 || k >= o.out.num_modes())
    return Status::InvalidArgument("mode " + std::to_string(k) +
                                   " out of range (K^N = " + std::to_string(o.out.num_modes()) + " joint modes)");
  return {};
}

template <typename T, typename U>
void copy_out(T* out, const U* src, size_t n) {
  std::memcpy(static_cast<void*>(out), static_cast<const void*>(src), n * sizeof(T));
}

// ------------------------------------------------ accessors, shared by both handles

uint32_t num_agents(const trajrt_outputs* o) { return o && o->valid ? static_cast<uint32_t>(o->out.num_agents()) : 0; }
int32_t num_samples(const trajrt_outputs* o) { return o && o->valid ? o->out.num_samples() : 0; }

trajrt_status get_agent_info(trajrt_outputs* o, uint32_t a, trajrt_agent_info* out) {
  return on_outputs(o, [&]() -> Status {
    TRAJRT_RETURN_IF_ERROR(check_agent(*o, a));
    if (!out) return Status::InvalidArgument("agent_info: out is NULL");
    const trajrt::AgentPrediction& info = o->out.agent(a);
    out->scene_index = static_cast<uint32_t>(info.scene_index);
    out->agent_type = info.agent_type;
    out->most_likely_z = info.most_likely_z;
    out->full_distribution_in_position_space = o->out.full_distribution_in_position_space(a) ? 1 : 0;
    return {};
  });
}

trajrt_status get_pz(trajrt_outputs* o, uint32_t a, float* out, size_t capacity) {
  return on_outputs(o, [&]() -> Status {
    TRAJRT_RETURN_IF_ERROR(check_agent(*o, a));
    const size_t n = static_cast<size_t>(o->out.num_modes());
    TRAJRT_RETURN_IF_ERROR(check_capacity(out ? capacity : 0, n, "pz"));
    copy_out(out, o->out.pz(a), n);
    return {};
  });
}

trajrt_status get_latent_pz(trajrt_outputs* o, uint32_t a, float* out, size_t capacity) {
  return on_outputs(o, [&]() -> Status {
    TRAJRT_RETURN_IF_ERROR(check_agent(*o, a));
    const size_t n = static_cast<size_t>(o->out.latent_n() * o->out.latent_k());
    TRAJRT_RETURN_IF_ERROR(check_capacity(out ? capacity : 0, n, "latent_pz"));
    copy_out(out, o->out.latent_pz(a), n);
    return {};
  });
}

trajrt_status get_covered_mass(trajrt_outputs* o, uint32_t a, float* out) {
  return on_outputs(o, [&]() -> Status {
    TRAJRT_RETURN_IF_ERROR(check_agent(*o, a));
    TRAJRT_RETURN_IF_ERROR(check_capacity(out ? 1 : 0, 1, "covered_mass"));
    *out = o->out.covered_mass(a);
    return {};
  });
}

// A path or per-step output of `per_step` elements per step: the checks every one shares.
Status check_path(const trajrt_outputs& o, uint32_t a, bool requested, const char* what, const char* flag,
                  size_t capacity, size_t per_step) {
  TRAJRT_RETURN_IF_ERROR(check_agent(o, a));
  TRAJRT_RETURN_IF_ERROR(check_requested(requested, what, flag));
  return check_capacity(capacity, static_cast<size_t>(o.out.horizon()) * per_step, what);
}

trajrt_status get_most_likely(trajrt_outputs* o, uint32_t a, float* out, size_t capacity) {
  return on_outputs(o, [&]() -> Status {
    TRAJRT_RETURN_IF_ERROR(
        check_path(*o, a, o->last_request.most_likely, "most_likely", "most_likely", out ? capacity : 0, 2));
    copy_out(out, o->out.most_likely(a), static_cast<size_t>(o->out.horizon()) * 2);
    return {};
  });
}

trajrt_status get_mode(trajrt_outputs* o, uint32_t a, int32_t k, float* out, size_t capacity) {
  return on_outputs(o, [&]() -> Status {
    TRAJRT_RETURN_IF_ERROR(check_path(*o, a, o->last_request.all_modes, "mode", "all_modes", out ? capacity : 0, 2));
    TRAJRT_RETURN_IF_ERROR(check_mode(*o, k));
    copy_out(out, o->out.mode(a, k), static_cast<size_t>(o->out.horizon()) * 2);
    return {};
  });
}

trajrt_status get_sample(trajrt_outputs* o, uint32_t a, int32_t s, float* out, size_t capacity) {
  return on_outputs(o, [&]() -> Status {
    TRAJRT_RETURN_IF_ERROR(check_agent(*o, a));
    if (s < 0 || s >= o->out.num_samples())
      return Status::InvalidArgument("sample " + std::to_string(s) + " out of range: the last predict drew " +
                                     std::to_string(o->out.num_samples()));
    TRAJRT_RETURN_IF_ERROR(check_path(*o, a, true, "sample", "num_samples", out ? capacity : 0, 2));
    copy_out(out, o->out.sample(a, s), static_cast<size_t>(o->out.horizon()) * 2);
    return {};
  });
}

trajrt_status get_most_likely_distribution(trajrt_outputs* o, uint32_t a, trajrt_gaussian2* out, size_t capacity) {
  return on_outputs(o, [&]() -> Status {
    TRAJRT_RETURN_IF_ERROR(check_path(*o, a, o->last_request.most_likely_distribution, "most_likely_distribution",
                                      "most_likely_distribution", out ? capacity : 0, 1));
    copy_out(out, o->out.most_likely_distribution(a), static_cast<size_t>(o->out.horizon()));
    return {};
  });
}

trajrt_status get_most_likely_controls(trajrt_outputs* o, uint32_t a, trajrt_control_gaussian* out, size_t capacity) {
  return on_outputs(o, [&]() -> Status {
    TRAJRT_RETURN_IF_ERROR(check_path(*o, a, o->last_request.most_likely_distribution, "most_likely_controls",
                                      "most_likely_distribution", out ? capacity : 0, 1));
    copy_out(out, o->out.most_likely_controls(a), static_cast<size_t>(o->out.horizon()));
    return {};
  });
}

trajrt_status get_mode_controls(trajrt_outputs* o, uint32_t a, int32_t k, trajrt_control_gaussian* out,
                                size_t capacity) {
  return on_outputs(o, [&]() -> Status {
    TRAJRT_RETURN_IF_ERROR(
        check_path(*o, a, o->last_request.all_modes, "mode_controls", "all_modes", out ? capacity : 0, 1));
    TRAJRT_RETURN_IF_ERROR(check_mode(*o, k));
    copy_out(out, o->out.mode_controls(a, k), static_cast<size_t>(o->out.horizon()));
    return {};
  });
}

trajrt_status get_full_distribution(trajrt_outputs* o, uint32_t a, int32_t step, trajrt_mixture_component* out,
                                    size_t capacity) {
  return on_outputs(o, [&]() -> Status {
    TRAJRT_RETURN_IF_ERROR(check_agent(*o, a));
    TRAJRT_RETURN_IF_ERROR(
        check_requested(o->last_request.full_distribution, "full_distribution", "full_distribution"));
    if (step < 0 || step >= o->out.horizon())
      return Status::InvalidArgument("step " + std::to_string(step) +
                                     " out of range (PH = " + std::to_string(o->out.horizon()) + ")");
    const size_t n = static_cast<size_t>(o->out.num_modes());
    TRAJRT_RETURN_IF_ERROR(check_capacity(out ? capacity : 0, n, "full_distribution"));
    copy_out(out, o->out.full_distribution(a, step), n);
    return {};
  });
}

int32_t condition_size(const trajrt_outputs* o, uint32_t a) {
  if (!o || !o->valid || a >= o->out.num_agents()) return -1;
  const int type = o->out.agent(a).agent_type;
  if (type < 0 || static_cast<size_t>(type) >= o->condition_size.size()) return -1;
  return o->condition_size[static_cast<size_t>(type)];
}

trajrt_status get_condition(trajrt_outputs* o, uint32_t a, float* out, size_t capacity) {
  return on_outputs(o, [&]() -> Status {
    TRAJRT_RETURN_IF_ERROR(check_agent(*o, a));
    TRAJRT_RETURN_IF_ERROR(check_requested(o->last_request.keep_condition, "condition", "keep_condition"));
    const int32_t size = condition_size(o, a);
    if (size < 0) return Status::Internal("condition size unknown for this agent's type");
    TRAJRT_RETURN_IF_ERROR(check_capacity(out ? capacity : 0, static_cast<size_t>(size), "condition"));
    copy_out(out, o->out.condition(a), static_cast<size_t>(size));
    return {};
  });
}

// A trajrt_precision passed as int32_t (both create_with_precision calls): any other value
// is invalid_argument, never an out-of-range enum.
trajrt::Status precision_from_c(const char* who, int32_t precision, trajrt::Precision& out) {
  if (precision != TRAJRT_PRECISION_FP32 && precision != TRAJRT_PRECISION_BF16)
    return trajrt::Status::InvalidArgument(std::string(who) + ": precision " + std::to_string(precision) +
                                           " is neither FP32 nor BF16");
  out = precision == TRAJRT_PRECISION_BF16 ? trajrt::Precision::bf16 : trajrt::Precision::fp32;
  return {};
}

trajrt_precision precision_to_c(trajrt::Precision p) {
  return p == trajrt::Precision::bf16 ? TRAJRT_PRECISION_BF16 : TRAJRT_PRECISION_FP32;
}

}  // namespace

extern "C" {

const char* trajrt_status_name(trajrt_status status) {
  if (status < TRAJRT_OK || status > TRAJRT_INTERNAL) return "unknown";
  return trajrt::status_code_name(static_cast<trajrt::StatusCode>(static_cast<int>(status)));
}

const char* trajrt_version(void) { return TRAJRT_VERSION_STRING; }
uint32_t trajrt_version_number(void) { return TRAJRT_VERSION_NUMBER; }

// ------------------------------------------------------------------- model

trajrt_status trajrt_model_load(const char* path, trajrt_model** out, char* error, size_t error_size) {
  if (out) *out = nullptr;
  trajrt::Status s = guarded([&]() -> trajrt::Status {
    if (!path) return trajrt::Status::InvalidArgument("trajrt_model_load: path is NULL");
    if (!out) return trajrt::Status::InvalidArgument("trajrt_model_load: out is NULL");
    auto model = trajrt::Model::load(path);
    if (!model.ok()) return model.status();
    *out = new trajrt_model{std::move(model).value()};
    return {};
  });
  return report(s, error, error_size);
}

void trajrt_model_destroy(trajrt_model* model) { delete model; }

double trajrt_model_dt(const trajrt_model* m) { return m ? m->model->environment.dt : 0.0; }
int32_t trajrt_model_prediction_horizon(const trajrt_model* m) {
  return m ? m->model->hyperparameters.prediction_horizon : 0;
}
int32_t trajrt_model_latent_k(const trajrt_model* m) { return m ? m->model->hyperparameters.latent_k : 0; }
int32_t trajrt_model_latent_n(const trajrt_model* m) { return m ? m->model->hyperparameters.latent_n : 0; }
int32_t trajrt_model_num_modes(const trajrt_model* m) { return m ? m->model->hyperparameters.joint_modes() : 0; }
int32_t trajrt_model_min_history(const trajrt_model* m) {
  return m ? m->model->hyperparameters.minimum_history_length : 0;
}
uint32_t trajrt_model_num_agent_types(const trajrt_model* m) {
  return m ? static_cast<uint32_t>(m->model->graph().agents.size()) : 0;
}
const char* trajrt_model_agent_type_name(const trajrt_model* m, uint32_t index) {
  if (!m || index >= m->model->graph().agents.size()) return nullptr;
  return m->model->graph().agents[index].node_type.c_str();
}
int32_t trajrt_model_state_dim(const trajrt_model* m, const char* node_type) {
  if (!m || !node_type) return -1;
  const trajrt::NodeTypeDef* t = m->model->find_node_type(node_type);
  return t ? static_cast<int32_t>(t->state.size()) : -1;
}

// --------------------------------------------------------------- predictor

trajrt_predictor_options trajrt_predictor_options_default(void) {
  const trajrt::PredictorOptions d;
  trajrt_predictor_options o;
  o.max_agents = static_cast<uint32_t>(d.max_agents);
  o.max_neighbors = static_cast<uint32_t>(d.max_neighbors);
  o.max_samples = d.max_samples;
  o.threads = d.threads;
  o.decoder_tile_rows = static_cast<uint32_t>(d.decoder_tile_rows);
  o.kernel_path = d.kernel_path;
  return o;
}

trajrt_status trajrt_predictor_create(const trajrt_model* model, const trajrt_predictor_options* options,
                                      trajrt_predictor** out, char* error, size_t error_size) {
  return trajrt_predictor_create_with_precision(model, options, TRAJRT_PRECISION_FP32, out, error, error_size);
}

trajrt_status trajrt_predictor_create_with_precision(const trajrt_model* model, const trajrt_predictor_options* options,
                                                     int32_t precision, trajrt_predictor** out, char* error,
                                                     size_t error_size) {
  if (out) *out = nullptr;
  trajrt::Status s = guarded([&]() -> trajrt::Status {
    if (!model) return trajrt::Status::InvalidArgument("trajrt_predictor_create: model is NULL");
    if (!out) return trajrt::Status::InvalidArgument("trajrt_predictor_create: out is NULL");
    const trajrt_predictor_options o = options ? *options : trajrt_predictor_options_default();
    trajrt::PredictorOptions po;
    TRAJRT_RETURN_IF_ERROR(precision_from_c("trajrt_predictor_create", precision, po.precision));
    trajrt::detail::copy_shared_options(o, po);
    auto predictor = trajrt::Predictor::create(model->model, po);
    if (!predictor.ok()) return predictor.status();
    auto p = std::make_unique<trajrt_predictor>();
    p->model = model->model;
    p->predictor = std::move(predictor).value();
    init_outputs(p->outputs, p->predictor->make_prediction(), *p->model, po.max_agents);
    p->tracks.resize(po.max_agents);
    *out = p.release();
    return {};
  });
  return report(s, error, error_size);
}

void trajrt_predictor_destroy(trajrt_predictor* predictor) { delete predictor; }

const char* trajrt_predictor_last_error(const trajrt_predictor* p) { return p ? p->outputs.last_error.c_str() : ""; }

const char* trajrt_predictor_kernel_path(const trajrt_predictor* p) { return p ? p->predictor->kernel_path() : ""; }

trajrt_precision trajrt_predictor_precision(const trajrt_predictor* p) {
  return p ? precision_to_c(p->predictor->precision()) : TRAJRT_PRECISION_FP32;
}

uint64_t trajrt_predictor_arena_bytes(const trajrt_predictor* p) { return p ? p->predictor->arena_bytes() : 0; }

// ----------------------------------------------------------------- predict

trajrt_predict_request trajrt_predict_request_default(void) {
  const trajrt::PredictRequest d;
  trajrt_predict_request r;
  r.most_likely = d.most_likely;
  r.all_modes = d.all_modes;
  r.most_likely_distribution = d.most_likely_distribution;
  r.full_distribution = d.full_distribution;
  r.num_samples = d.num_samples;
  r.seed = d.seed;
  r.keep_condition = d.keep_condition;
  r.only_agents = nullptr;
  r.num_only_agents = 0;
  r.deadline_us = d.deadline_us;
  return r;
}

trajrt_status trajrt_predict(trajrt_predictor* p, const trajrt_scene* scene, int32_t t,
                             const trajrt_predict_request* request) {
  return on_outputs(outputs_of(p), [&]() -> Status {
    return predict_into(p->outputs, request, [&](const trajrt::PredictRequest& r) -> Status {
      if (!scene) return Status::InvalidArgument("trajrt_predict: scene is NULL");
      if (scene->num_agents > 0 && !scene->agents)
        return Status::InvalidArgument("trajrt_predict: scene.agents is NULL");
      if (scene->num_agents > p->tracks.size())
        return Status::CapacityExceeded("scene has " + std::to_string(scene->num_agents) +
                                        " agents, the predictor's max_agents is " + std::to_string(p->tracks.size()));
      for (uint32_t i = 0; i < scene->num_agents; ++i) {
        const trajrt_agent_track& a = scene->agents[i];
        if (!a.id || !a.type) return Status::InvalidArgument("agent " + std::to_string(i) + ": id or type is NULL");
        if (a.num_steps > 0 && !a.states)
          return Status::InvalidArgument("agent " + std::to_string(i) + " ('" + a.id + "'): states is NULL");
        p->tracks[i] = {a.id, a.type, a.first_timestep, a.num_steps, a.states, a.state_dim, a.is_robot != 0};
      }
      trajrt::SceneMap map;
      trajrt::Scene s;
      s.dt = scene->dt;
      s.agents = p->tracks.data();
      s.num_agents = scene->num_agents;
      if (scene->map) {
        if (!scene->map->data) return Status::InvalidArgument("trajrt_predict: scene.map.data is NULL");
        map.data = scene->map->data;
        map.channels = scene->map->channels;
        map.size_x = scene->map->size_x;
        map.size_y = scene->map->size_y;
        std::memcpy(map.homography, scene->map->homography, sizeof map.homography);
        s.map = &map;
      }
      return p->predictor->predict(s, t, r, p->outputs.out);
    });
  });
}

// ----------------------------------------------------------------- outputs

// The output accessors of one handle type, trajrt_<prefix>_*: each calls the shared
// implementation above on the handle's outputs, so both predictor kinds read theirs alike.
#define TRAJRT_DEFINE_ACCESSORS(prefix, Handle)                                                                      \
  uint32_t trajrt_##prefix##_num_agents(const Handle* p) { return num_agents(outputs_of(p)); }                       \
  int32_t trajrt_##prefix##_horizon(const Handle* p) { return p ? p->outputs.out.horizon() : 0; }                    \
  int32_t trajrt_##prefix##_latent_k(const Handle* p) { return p ? p->outputs.out.latent_k() : 0; }                  \
  int32_t trajrt_##prefix##_latent_n(const Handle* p) { return p ? p->outputs.out.latent_n() : 0; }                  \
  int32_t trajrt_##prefix##_num_modes(const Handle* p) { return p ? p->outputs.out.num_modes() : 0; }                \
  int32_t trajrt_##prefix##_num_samples(const Handle* p) { return num_samples(outputs_of(p)); }                      \
  trajrt_status trajrt_##prefix##_get_agent_info(Handle* p, uint32_t a, trajrt_agent_info* out) {                    \
    return get_agent_info(outputs_of(p), a, out);                                                                    \
  }                                                                                                                  \
  trajrt_status trajrt_##prefix##_get_pz(Handle* p, uint32_t a, float* out, size_t capacity) {                       \
    return get_pz(outputs_of(p), a, out, capacity);                                                                  \
  }                                                                                                                  \
  trajrt_status trajrt_##prefix##_get_latent_pz(Handle* p, uint32_t a, float* out, size_t capacity) {                \
    return get_latent_pz(outputs_of(p), a, out, capacity);                                                           \
  }                                                                                                                  \
  trajrt_status trajrt_##prefix##_get_covered_mass(Handle* p, uint32_t a, float* out) {                              \
    return get_covered_mass(outputs_of(p), a, out);                                                                  \
  }                                                                                                                  \
  trajrt_status trajrt_##prefix##_get_most_likely(Handle* p, uint32_t a, float* out, size_t capacity) {              \
    return get_most_likely(outputs_of(p), a, out, capacity);                                                         \
  }                                                                                                                  \
  trajrt_status trajrt_##prefix##_get_mode(Handle* p, uint32_t a, int32_t k, float* out, size_t capacity) {          \
    return get_mode(outputs_of(p), a, k, out, capacity);                                                             \
  }                                                                                                                  \
  trajrt_status trajrt_##prefix##_get_sample(Handle* p, uint32_t a, int32_t s, float* out, size_t capacity) {        \
    return get_sample(outputs_of(p), a, s, out, capacity);                                                           \
  }                                                                                                                  \
  trajrt_status trajrt_##prefix##_get_most_likely_distribution(Handle* p, uint32_t a, trajrt_gaussian2* out,         \
                                                               size_t capacity) {                                    \
    return get_most_likely_distribution(outputs_of(p), a, out, capacity);                                            \
  }                                                                                                                  \
  trajrt_status trajrt_##prefix##_get_most_likely_controls(Handle* p, uint32_t a, trajrt_control_gaussian* out,      \
                                                           size_t capacity) {                                        \
    return get_most_likely_controls(outputs_of(p), a, out, capacity);                                                \
  }                                                                                                                  \
  trajrt_status trajrt_##prefix##_get_mode_controls(Handle* p, uint32_t a, int32_t k, trajrt_control_gaussian* out,  \
                                                    size_t capacity) {                                               \
    return get_mode_controls(outputs_of(p), a, k, out, capacity);                                                    \
  }                                                                                                                  \
  trajrt_status trajrt_##prefix##_get_full_distribution(Handle* p, uint32_t a, int32_t step,                         \
                                                        trajrt_mixture_component* out, size_t capacity) {            \
    return get_full_distribution(outputs_of(p), a, step, out, capacity);                                             \
  }                                                                                                                  \
  int32_t trajrt_##prefix##_condition_size(const Handle* p, uint32_t a) { return condition_size(outputs_of(p), a); } \
  trajrt_status trajrt_##prefix##_get_condition(Handle* p, uint32_t a, float* out, size_t capacity) {                \
    return get_condition(outputs_of(p), a, out, capacity);                                                           \
  }

TRAJRT_DEFINE_ACCESSORS(predictor, trajrt_predictor)
TRAJRT_DEFINE_ACCESSORS(online_predictor, trajrt_online_predictor)

// -------------------------------------------------------- online predictor

trajrt_online_options trajrt_online_options_default(void) {
  const trajrt::OnlineOptions d;
  trajrt_online_options o;
  o.incremental = d.encoder == trajrt::OnlineEncoder::incremental ? 1 : 0;
  o.max_agents = static_cast<uint32_t>(d.max_agents);
  o.max_neighbors = static_cast<uint32_t>(d.max_neighbors);
  o.max_samples = d.max_samples;
  o.threads = d.threads;
  o.decoder_tile_rows = static_cast<uint32_t>(d.decoder_tile_rows);
  o.max_id_length = static_cast<uint32_t>(d.max_id_length);
  o.kernel_path = d.kernel_path;
  return o;
}

trajrt_status trajrt_online_predictor_create(const trajrt_model* model, const trajrt_online_options* options,
                                             trajrt_online_predictor** out, char* error, size_t error_size) {
  return trajrt_online_predictor_create_with_precision(model, options, TRAJRT_PRECISION_FP32, out, error, error_size);
}

trajrt_status trajrt_online_predictor_create_with_precision(const trajrt_model* model,
                                                            const trajrt_online_options* options, int32_t precision,
                                                            trajrt_online_predictor** out, char* error,
                                                            size_t error_size) {
  if (out) *out = nullptr;
  const Status s = guarded([&]() -> Status {
    if (!model) return Status::InvalidArgument("trajrt_online_predictor_create: model is NULL");
    if (!out) return Status::InvalidArgument("trajrt_online_predictor_create: out is NULL");
    const trajrt_online_options o = options ? *options : trajrt_online_options_default();
    trajrt::OnlineOptions oo;
    TRAJRT_RETURN_IF_ERROR(precision_from_c("trajrt_online_predictor_create", precision, oo.precision));
    oo.encoder = o.incremental ? trajrt::OnlineEncoder::incremental : trajrt::OnlineEncoder::window;
    trajrt::detail::copy_shared_options(o, oo);
    oo.max_id_length = o.max_id_length;
    auto online = trajrt::OnlinePredictor::create(model->model, oo);
    if (!online.ok()) return online.status();
    auto p = std::make_unique<trajrt_online_predictor>();
    p->model = model->model;
    p->online = std::move(online).value();
    init_outputs(p->outputs, p->online->make_prediction(), *p->model, oo.max_agents);
    p->frame.resize(oo.max_agents);
    *out = p.release();
    return {};
  });
  return report(s, error, error_size);
}

void trajrt_online_predictor_destroy(trajrt_online_predictor* p) { delete p; }

const char* trajrt_online_predictor_last_error(const trajrt_online_predictor* p) {
  return p ? p->outputs.last_error.c_str() : "";
}

trajrt_precision trajrt_online_predictor_precision(const trajrt_online_predictor* p) {
  return p ? precision_to_c(p->online->precision()) : TRAJRT_PRECISION_FP32;
}

trajrt_status trajrt_online_predictor_step(trajrt_online_predictor* p, int32_t t, const trajrt_frame_agent* agents,
                                           uint32_t num_agents) {
  return on_outputs(outputs_of(p), [&]() -> Status {
    if (num_agents > 0 && !agents) return Status::InvalidArgument("trajrt_online_predictor_step: agents is NULL");
    if (num_agents > p->frame.size())
      return Status::CapacityExceeded("the frame has " + std::to_string(num_agents) +
                                      " agents, the online predictor's max_agents is " +
                                      std::to_string(p->frame.size()));
    for (uint32_t i = 0; i < num_agents; ++i) {
      const trajrt_frame_agent& a = agents[i];
      if (!a.id || !a.type) return Status::InvalidArgument("frame agent " + std::to_string(i) + ": id or type is NULL");
      p->frame[i] = {a.id, a.type, a.state, a.state_dim, a.x, a.y, a.heading, a.is_robot != 0};
    }
    return p->online->step(t, trajrt::Frame{p->frame.data(), num_agents});
  });
}

trajrt_status trajrt_online_predictor_predict(trajrt_online_predictor* p, const trajrt_predict_request* request) {
  return on_outputs(outputs_of(p), [&]() -> Status {
    return predict_into(p->outputs, request,
                        [&](const trajrt::PredictRequest& r) { return p->online->predict(r, p->outputs.out); });
  });
}

trajrt_status trajrt_online_predictor_get_agent_id(trajrt_online_predictor* p, uint32_t a, char* out, size_t capacity) {
  return on_outputs(outputs_of(p), [&]() -> Status {
    TRAJRT_RETURN_IF_ERROR(check_agent(p->outputs, a));
    const std::string_view id = p->online->agent_id(p->outputs.out.agent(a).scene_index);
    TRAJRT_RETURN_IF_ERROR(check_capacity(out ? capacity : 0, id.size() + 1, "agent_id"));
    std::memcpy(out, id.data(), id.size());
    out[id.size()] = '\0';
    return {};
  });
}

}  // extern "C"
