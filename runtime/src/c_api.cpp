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

#include "trajrt/model_graph.h"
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

struct trajrt_predictor {
  std::shared_ptr<const trajrt::Model> model;
  std::unique_ptr<trajrt::Predictor> predictor;
  trajrt::Prediction out;
  trajrt::PredictRequest last_request;  // what the outputs hold (only_agents cleared)
  std::vector<trajrt::AgentTrack> tracks;  // capacity max_agents: predict converts into it
  std::vector<size_t> only_agents;         // capacity max_agents
  std::vector<int> condition_size;         // per model agent type
  std::string last_error;
};

namespace {

trajrt_status to_c(trajrt::StatusCode code) { return static_cast<trajrt_status>(static_cast<int>(code)); }

void copy_message(const std::string& message, char* error, size_t error_size) {
  if (!error || error_size == 0) return;
  const size_t n = std::min(message.size(), error_size - 1);
  std::memcpy(error, message.data(), n);
  error[n] = '\0';
}

// Runs `body` (returning trajrt::Status), converting exceptions to TRAJRT_INTERNAL.
template <typename F>
trajrt::Status guarded(F&& body) noexcept {
  try {
    return body();
  } catch (const std::bad_alloc&) {
    return trajrt::Status::Internal("out of memory");
  } catch (const std::exception& e) {
    try {
      return trajrt::Status::Internal(std::string("unexpected exception: ") + e.what());
    } catch (...) {
    }
  } catch (...) {
  }
  return trajrt::Status(trajrt::StatusCode::internal, std::string());
}

// A call on a predictor: records the message (cleared on success).
template <typename F>
trajrt_status on_predictor(trajrt_predictor* p, F&& body) noexcept {
  if (!p) return TRAJRT_INVALID_ARGUMENT;
  trajrt::Status s = guarded(body);
  try {
    if (s.ok()) p->last_error.clear();
    else p->last_error = s.message().empty() ? std::string(trajrt::status_code_name(s.code())) : s.message();
  } catch (...) {
    p->last_error.clear();  // clear() never allocates
  }
  return to_c(s.code());
}

trajrt::Status check_agent(const trajrt_predictor& p, uint32_t a) {
  if (a >= p.out.num_agents())
    return trajrt::Status::InvalidArgument("agent " + std::to_string(a) + " out of range: the last predict has " +
                                           std::to_string(p.out.num_agents()) + " agents");
  return {};
}

trajrt::Status check_capacity(size_t capacity, size_t needed, const char* what) {
  if (capacity < needed)
    return trajrt::Status::InvalidArgument(std::string(what) + ": the buffer holds " + std::to_string(capacity) +
                                           " elements, " + std::to_string(needed) + " needed");
  return {};
}

trajrt::Status check_requested(bool requested, const char* what, const char* flag) {
  if (!requested)
    return trajrt::Status::InvalidArgument(std::string(what) + ": the last predict did not request it (" + flag + ")");
  return {};
}

template <typename T, typename U>
void copy_out(T* out, const U* src, size_t n) {
  std::memcpy(static_cast<void*>(out), static_cast<const void*>(src), n * sizeof(T));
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
  copy_message(s.ok() ? std::string() : s.to_string(), error, error_size);
  return to_c(s.code());
}

void trajrt_model_destroy(trajrt_model* model) { delete model; }

double trajrt_model_dt(const trajrt_model* m) { return m ? m->model->environment.dt : 0.0; }
int32_t trajrt_model_prediction_horizon(const trajrt_model* m) {
  return m ? m->model->hyperparameters.prediction_horizon : 0;
}
int32_t trajrt_model_latent_k(const trajrt_model* m) {
  return m ? m->model->hyperparameters.latent_k : 0;
}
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
  if (out) *out = nullptr;
  trajrt::Status s = guarded([&]() -> trajrt::Status {
    if (!model) return trajrt::Status::InvalidArgument("trajrt_predictor_create: model is NULL");
    if (!out) return trajrt::Status::InvalidArgument("trajrt_predictor_create: out is NULL");
    const trajrt_predictor_options o = options ? *options : trajrt_predictor_options_default();
    trajrt::PredictorOptions po;
    po.max_agents = o.max_agents;
    po.max_neighbors = o.max_neighbors;
    po.max_samples = o.max_samples;
    po.threads = o.threads;
    po.decoder_tile_rows = o.decoder_tile_rows;
    po.kernel_path = o.kernel_path;
    auto predictor = trajrt::Predictor::create(model->model, po);
    if (!predictor.ok()) return predictor.status();
    auto p = std::make_unique<trajrt_predictor>();
    p->model = model->model;
    p->predictor = std::move(predictor).value();
    p->out = p->predictor->make_prediction();
    p->last_request.most_likely = false;  // nothing predicted yet
    p->tracks.resize(po.max_agents);
    p->only_agents.resize(po.max_agents);
    for (const trajrt::AgentModel& agent : p->model->graph().agents)
      p->condition_size.push_back(trajrt::condition_size(agent));
    p->last_error.reserve(256);
    *out = p.release();
    return {};
  });
  copy_message(s.ok() ? std::string() : s.to_string(), error, error_size);
  return to_c(s.code());
}

void trajrt_predictor_destroy(trajrt_predictor* predictor) { delete predictor; }

const char* trajrt_predictor_last_error(const trajrt_predictor* p) { return p ? p->last_error.c_str() : ""; }

const char* trajrt_predictor_kernel_path(const trajrt_predictor* p) {
  return p ? p->predictor->kernel_path() : "";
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
  return r;
}

trajrt_status trajrt_predict(trajrt_predictor* p, const trajrt_scene* scene, int32_t t,
                             const trajrt_predict_request* request) {
  return on_predictor(p, [&]() -> trajrt::Status {
    p->last_request = trajrt::PredictRequest{};
    p->last_request.most_likely = false;
    if (!scene) return trajrt::Status::InvalidArgument("trajrt_predict: scene is NULL");
    if (scene->num_agents > 0 && !scene->agents)
      return trajrt::Status::InvalidArgument("trajrt_predict: scene.agents is NULL");
    if (scene->num_agents > p->tracks.size())
      return trajrt::Status::CapacityExceeded("scene has " + std::to_string(scene->num_agents) +
                                              " agents, the predictor's max_agents is " +
                                              std::to_string(p->tracks.size()));
    for (uint32_t i = 0; i < scene->num_agents; ++i) {
      const trajrt_agent_track& a = scene->agents[i];
      if (!a.id || !a.type)
        return trajrt::Status::InvalidArgument("agent " + std::to_string(i) + ": id or type is NULL");
      if (a.num_steps > 0 && !a.states)
        return trajrt::Status::InvalidArgument("agent " + std::to_string(i) + " ('" + a.id + "'): states is NULL");
      trajrt::AgentTrack& track = p->tracks[i];
      track.id = a.id;
      track.type = a.type;
      track.first_timestep = a.first_timestep;
      track.num_steps = a.num_steps;
      track.states = a.states;
      track.state_dim = a.state_dim;
      track.is_robot = a.is_robot != 0;
    }
    trajrt::SceneMap map;
    trajrt::Scene s;
    s.dt = scene->dt;
    s.agents = p->tracks.data();
    s.num_agents = scene->num_agents;
    if (scene->map) {
      map.data = scene->map->data;
      map.channels = scene->map->channels;
      map.size_x = scene->map->size_x;
      map.size_y = scene->map->size_y;
      std::memcpy(map.homography, scene->map->homography, sizeof map.homography);
      if (!map.data) return trajrt::Status::InvalidArgument("trajrt_predict: scene.map.data is NULL");
      s.map = &map;
    }
    trajrt::PredictRequest r;
    if (request) {
      r.most_likely = request->most_likely != 0;
      r.all_modes = request->all_modes != 0;
      r.most_likely_distribution = request->most_likely_distribution != 0;
      r.full_distribution = request->full_distribution != 0;
      r.num_samples = request->num_samples;
      r.seed = request->seed;
      r.keep_condition = request->keep_condition != 0;
      if (request->num_only_agents > 0) {
        if (!request->only_agents)
          return trajrt::Status::InvalidArgument("trajrt_predict: request.only_agents is NULL");
        if (request->num_only_agents > p->only_agents.size())
          return trajrt::Status::CapacityExceeded("request.only_agents lists " +
                                                  std::to_string(request->num_only_agents) +
                                                  " agents, more than max_agents");
        for (uint32_t i = 0; i < request->num_only_agents; ++i) p->only_agents[i] = request->only_agents[i];
        r.only_agents = p->only_agents.data();
        r.num_only_agents = request->num_only_agents;
      }
    }
    TRAJRT_RETURN_IF_ERROR(p->predictor->predict(s, t, r, p->out));
    r.only_agents = nullptr;
    r.num_only_agents = 0;
    p->last_request = r;
    return {};
  });
}

// ----------------------------------------------------------------- outputs

uint32_t trajrt_predictor_num_agents(const trajrt_predictor* p) {
  return p ? static_cast<uint32_t>(p->out.num_agents()) : 0;
}
int32_t trajrt_predictor_horizon(const trajrt_predictor* p) { return p ? p->out.horizon() : 0; }
int32_t trajrt_predictor_latent_k(const trajrt_predictor* p) { return p ? p->out.latent_k() : 0; }
int32_t trajrt_predictor_latent_n(const trajrt_predictor* p) { return p ? p->out.latent_n() : 0; }
int32_t trajrt_predictor_num_modes(const trajrt_predictor* p) { return p ? p->out.num_modes() : 0; }
int32_t trajrt_predictor_num_samples(const trajrt_predictor* p) { return p ? p->out.num_samples() : 0; }

trajrt_status trajrt_predictor_get_agent_info(trajrt_predictor* p, uint32_t a, trajrt_agent_info* out) {
  return on_predictor(p, [&]() -> trajrt::Status {
    TRAJRT_RETURN_IF_ERROR(check_agent(*p, a));
    if (!out) return trajrt::Status::InvalidArgument("agent_info: out is NULL");
    const trajrt::AgentPrediction& info = p->out.agent(a);
    out->scene_index = static_cast<uint32_t>(info.scene_index);
    out->agent_type = info.agent_type;
    out->most_likely_z = info.most_likely_z;
    out->full_distribution_in_position_space = p->out.full_distribution_in_position_space(a) ? 1 : 0;
    return {};
  });
}

trajrt_status trajrt_predictor_get_pz(trajrt_predictor* p, uint32_t a, float* out, size_t capacity) {
  return on_predictor(p, [&]() -> trajrt::Status {
    TRAJRT_RETURN_IF_ERROR(check_agent(*p, a));
    const size_t n = static_cast<size_t>(p->out.num_modes());
    TRAJRT_RETURN_IF_ERROR(check_capacity(out ? capacity : 0, n, "pz"));
    copy_out(out, p->out.pz(a), n);
    return {};
  });
}

trajrt_status trajrt_predictor_get_latent_pz(trajrt_predictor* p, uint32_t a, float* out, size_t capacity) {
  return on_predictor(p, [&]() -> trajrt::Status {
    TRAJRT_RETURN_IF_ERROR(check_agent(*p, a));
    const size_t n = static_cast<size_t>(p->out.latent_n() * p->out.latent_k());
    TRAJRT_RETURN_IF_ERROR(check_capacity(out ? capacity : 0, n, "latent_pz"));
    copy_out(out, p->out.latent_pz(a), n);
    return {};
  });
}

trajrt_status trajrt_predictor_get_most_likely(trajrt_predictor* p, uint32_t a, float* out, size_t capacity) {
  return on_predictor(p, [&]() -> trajrt::Status {
    TRAJRT_RETURN_IF_ERROR(check_agent(*p, a));
    TRAJRT_RETURN_IF_ERROR(check_requested(p->last_request.most_likely, "most_likely", "most_likely"));
    const size_t n = static_cast<size_t>(p->out.horizon()) * 2;
    TRAJRT_RETURN_IF_ERROR(check_capacity(out ? capacity : 0, n, "most_likely"));
    copy_out(out, p->out.most_likely(a), n);
    return {};
  });
}

trajrt_status trajrt_predictor_get_mode(trajrt_predictor* p, uint32_t a, int32_t k, float* out, size_t capacity) {
  return on_predictor(p, [&]() -> trajrt::Status {
    TRAJRT_RETURN_IF_ERROR(check_agent(*p, a));
    TRAJRT_RETURN_IF_ERROR(check_requested(p->last_request.all_modes, "mode", "all_modes"));
    if (k < 0 || k >= p->out.num_modes())
      return trajrt::Status::InvalidArgument("mode " + std::to_string(k) + " out of range (K = " +
                                             std::to_string(p->out.num_modes()) + ")");
    const size_t n = static_cast<size_t>(p->out.horizon()) * 2;
    TRAJRT_RETURN_IF_ERROR(check_capacity(out ? capacity : 0, n, "mode"));
    copy_out(out, p->out.mode(a, k), n);
    return {};
  });
}

trajrt_status trajrt_predictor_get_sample(trajrt_predictor* p, uint32_t a, int32_t s, float* out, size_t capacity) {
  return on_predictor(p, [&]() -> trajrt::Status {
    TRAJRT_RETURN_IF_ERROR(check_agent(*p, a));
    if (s < 0 || s >= p->out.num_samples())
      return trajrt::Status::InvalidArgument("sample " + std::to_string(s) + " out of range: the last predict drew " +
                                             std::to_string(p->out.num_samples()));
    const size_t n = static_cast<size_t>(p->out.horizon()) * 2;
    TRAJRT_RETURN_IF_ERROR(check_capacity(out ? capacity : 0, n, "sample"));
    copy_out(out, p->out.sample(a, s), n);
    return {};
  });
}

trajrt_status trajrt_predictor_get_most_likely_distribution(trajrt_predictor* p, uint32_t a, trajrt_gaussian2* out,
                                                            size_t capacity) {
  return on_predictor(p, [&]() -> trajrt::Status {
    TRAJRT_RETURN_IF_ERROR(check_agent(*p, a));
    TRAJRT_RETURN_IF_ERROR(check_requested(p->last_request.most_likely_distribution, "most_likely_distribution",
                                           "most_likely_distribution"));
    const size_t n = static_cast<size_t>(p->out.horizon());
    TRAJRT_RETURN_IF_ERROR(check_capacity(out ? capacity : 0, n, "most_likely_distribution"));
    copy_out(out, p->out.most_likely_distribution(a), n);
    return {};
  });
}

trajrt_status trajrt_predictor_get_most_likely_controls(trajrt_predictor* p, uint32_t a,
                                                        trajrt_control_gaussian* out, size_t capacity) {
  return on_predictor(p, [&]() -> trajrt::Status {
    TRAJRT_RETURN_IF_ERROR(check_agent(*p, a));
    TRAJRT_RETURN_IF_ERROR(check_requested(p->last_request.most_likely_distribution, "most_likely_controls",
                                           "most_likely_distribution"));
    const size_t n = static_cast<size_t>(p->out.horizon());
    TRAJRT_RETURN_IF_ERROR(check_capacity(out ? capacity : 0, n, "most_likely_controls"));
    copy_out(out, p->out.most_likely_controls(a), n);
    return {};
  });
}

trajrt_status trajrt_predictor_get_mode_controls(trajrt_predictor* p, uint32_t a, int32_t k,
                                                 trajrt_control_gaussian* out, size_t capacity) {
  return on_predictor(p, [&]() -> trajrt::Status {
    TRAJRT_RETURN_IF_ERROR(check_agent(*p, a));
    TRAJRT_RETURN_IF_ERROR(check_requested(p->last_request.all_modes, "mode_controls", "all_modes"));
    if (k < 0 || k >= p->out.num_modes())
      return trajrt::Status::InvalidArgument("mode " + std::to_string(k) + " out of range (K = " +
                                             std::to_string(p->out.num_modes()) + ")");
    const size_t n = static_cast<size_t>(p->out.horizon());
    TRAJRT_RETURN_IF_ERROR(check_capacity(out ? capacity : 0, n, "mode_controls"));
    copy_out(out, p->out.mode_controls(a, k), n);
    return {};
  });
}

trajrt_status trajrt_predictor_get_full_distribution(trajrt_predictor* p, uint32_t a, int32_t step,
                                                     trajrt_mixture_component* out, size_t capacity) {
  return on_predictor(p, [&]() -> trajrt::Status {
    TRAJRT_RETURN_IF_ERROR(check_agent(*p, a));
    TRAJRT_RETURN_IF_ERROR(check_requested(p->last_request.full_distribution, "full_distribution",
                                           "full_distribution"));
    if (step < 0 || step >= p->out.horizon())
      return trajrt::Status::InvalidArgument("step " + std::to_string(step) + " out of range (PH = " +
                                             std::to_string(p->out.horizon()) + ")");
    const size_t n = static_cast<size_t>(p->out.num_modes());
    TRAJRT_RETURN_IF_ERROR(check_capacity(out ? capacity : 0, n, "full_distribution"));
    copy_out(out, p->out.full_distribution(a, step), n);
    return {};
  });
}

int32_t trajrt_predictor_condition_size(const trajrt_predictor* p, uint32_t a) {
  if (!p || a >= p->out.num_agents()) return -1;
  const int type = p->out.agent(a).agent_type;
  if (type < 0 || static_cast<size_t>(type) >= p->condition_size.size()) return -1;
  return p->condition_size[static_cast<size_t>(type)];
}

trajrt_status trajrt_predictor_get_condition(trajrt_predictor* p, uint32_t a, float* out, size_t capacity) {
  return on_predictor(p, [&]() -> trajrt::Status {
    TRAJRT_RETURN_IF_ERROR(check_agent(*p, a));
    TRAJRT_RETURN_IF_ERROR(check_requested(p->last_request.keep_condition, "condition", "keep_condition"));
    const int32_t size = trajrt_predictor_condition_size(p, a);
    if (size < 0) return trajrt::Status::Internal("condition size unknown for this agent's type");
    const size_t n = static_cast<size_t>(size);
    TRAJRT_RETURN_IF_ERROR(check_capacity(out ? capacity : 0, n, "condition"));
    copy_out(out, p->out.condition(a), n);
    return {};
  });
}

}  // extern "C"
