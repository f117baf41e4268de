// libFuzzer target: structure-aware mutations of real converted models. The input is
// not a model file but a program of edits: byte 0 picks a model (eth_vel, int_ee_me,
// robot, ped_n2k5), then each 6-byte record edits one field of a copy of it through the
// FlatBuffers mutable accessors, so the verifier still passes and the semantic checks
// (validate_model, validate_roles, the budget) are what stands between the edit and the
// executor. Edit kinds: a value shape dim, a tensor shape dim, an op input / output /
// param index, an op attribute (Linear, LSTM, GRU, Conv2d, attention sizes, Conv2d
// kernel / stride / padding), a value role or edge type, a state layout, standardization
// or robot state shortened, a hyperparameter, an edge type's neighbor_state_dim, a map
// encoder field. A file that loads is run as fuzz_model_load runs one: Predictor::create
// with small options and one predict (most likely, all modes, 2 samples).
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "fuzz_common.h"
#include "trajrt/model.h"
#include "trajrt/model_graph.h"
#include "trajrt/predictor.h"
#include "trajrt_generated.h"

namespace {

namespace fb = trajrt::fb;
using Bytes = std::vector<uint64_t>;  // 8-byte aligned storage for the FlatBuffers buffer

struct Seed {
  Bytes words;
  size_t size = 0;
};

const std::vector<Seed>& seeds() {
  static const std::vector<Seed> all = [] {
    std::vector<Seed> s;
    for (const char* name : {"eth_vel", "int_ee_me", "robot", "ped_n2k5"}) {
      const auto model = trajrt::fuzz::load_model_or_die(name);
      const size_t n = model->graph().file().size();
      Seed seed{Bytes((n + 7) / 8), n};
      std::memcpy(seed.words.data(), model->graph().file().data(), n);
      s.push_back(std::move(seed));
    }
    return s;
  }();
  return all;
}

// A replacement for an int field: near the old value, or one of the values that break sizes.
int32_t new_int(int32_t old, uint8_t pick) {
  static const int32_t special[] = {-1, 0, 1, 2, 3, 4, 7, 64, 65536, 1 << 20, 0x7fffffff, -0x7fffffff - 1};
  if (pick < 128) return old + static_cast<int32_t>(pick % 9) - 4;
  if (pick < 192) return old * 2;
  return special[pick % (sizeof special / sizeof special[0])];
}

template <typename T>
void shrink(flatbuffers::Vector<T>* v, uint8_t pick) {
  if (v && v->size() > 0) flatbuffers::WriteScalar(reinterpret_cast<uint8_t*>(v), pick % v->size());
}

void edit_int_vector(flatbuffers::Vector<int32_t>* v, uint8_t index, uint8_t pick) {
  if (v && v->size() > 0) v->Mutate(index % v->size(), new_int(v->Get(index % v->size()), pick));
}

fb::Graph* graph_of(fb::AgentGraph* a, uint8_t which) {
  switch (which % 4) {
    case 0:
      return a->mutable_encoder();
    case 1:
      return a->mutable_decoder_initial();
    case 2:
      return a->mutable_decoder_step();
    default:
      return a->mutable_dynamics() ? a->mutable_dynamics()->mutable_initializer() : nullptr;
  }
}

void edit_attrs(fb::Op* op, uint8_t field, uint8_t pick) {
  void* attrs = op->mutable_attrs();
  if (!attrs) return;
  const int f = field % 3;
  switch (op->attrs_type()) {
    case fb::OpAttrs::LinearAttrs: {
      auto* a = static_cast<fb::LinearAttrs*>(attrs);
      (void)(f == 0 ? a->mutate_in_features(new_int(a->in_features(), pick))
                    : a->mutate_out_features(new_int(a->out_features(), pick)));
      break;
    }
    case fb::OpAttrs::LstmAttrs: {
      auto* a = static_cast<fb::LstmAttrs*>(attrs);
      (void)(f == 0 ? a->mutate_input_size(new_int(a->input_size(), pick))
                    : a->mutate_hidden_size(new_int(a->hidden_size(), pick)));
      break;
    }
    case fb::OpAttrs::GruCellAttrs: {
      auto* a = static_cast<fb::GruCellAttrs*>(attrs);
      (void)(f == 0 ? a->mutate_input_size(new_int(a->input_size(), pick))
                    : a->mutate_hidden_size(new_int(a->hidden_size(), pick)));
      break;
    }
    case fb::OpAttrs::Conv2dAttrs: {
      auto* a = static_cast<fb::Conv2dAttrs*>(attrs);
      if (f == 0)
        (void)a->mutate_in_channels(new_int(a->in_channels(), pick));
      else if (f == 1)
        (void)a->mutate_out_channels(new_int(a->out_channels(), pick));
      else
        edit_int_vector(pick % 3 == 0   ? a->mutable_kernel()
                        : pick % 3 == 1 ? a->mutable_stride()
                                        : a->mutable_padding(),
                        pick >> 2, pick);
      break;
    }
    case fb::OpAttrs::AttentionAttrs: {
      auto* a = static_cast<fb::AttentionAttrs*>(attrs);
      (void)(f == 0   ? a->mutate_key_size(new_int(a->key_size(), pick))
             : f == 1 ? a->mutate_query_size(new_int(a->query_size(), pick))
                      : a->mutate_hidden_size(new_int(a->hidden_size(), pick)));
      break;
    }
    default:
      break;
  }
}

void edit_op(fb::Graph* g, const uint8_t* r) {
  auto* ops = g->mutable_ops();
  if (ops->size() == 0) return;
  fb::Op* op = ops->GetMutableObject(r[2] % ops->size());
  switch (r[3] % 4) {
    case 0:
      edit_int_vector(op->mutable_inputs(), r[4], r[5]);
      break;
    case 1:
      edit_int_vector(op->mutable_outputs(), r[4], r[5]);
      break;
    case 2:
      if (op->mutable_params() && op->params()->size() > 0)
        op->mutable_params()->Mutate(
            r[4] % op->params()->size(),
            static_cast<uint32_t>(new_int(static_cast<int32_t>(op->params()->Get(r[4] % op->params()->size())), r[5])));
      break;
    default:
      edit_attrs(op, r[4], r[5]);
      break;
  }
}

void edit_value(fb::Graph* g, const uint8_t* r) {
  auto* values = g->mutable_values();
  if (values->size() == 0) return;
  fb::Value* v = values->GetMutableObject(r[2] % values->size());
  switch (r[3] % 4) {
    case 0:
    case 1:
      edit_int_vector(v->mutable_shape(), r[4], r[5]);
      break;
    case 2:
      (void)v->mutate_role(static_cast<fb::ValueRole>(r[5] % (static_cast<int>(fb::ValueRole::MAX) + 2)));
      break;
    default:
      if (!v->mutate_edge_type(new_int(v->edge_type(), r[5]))) shrink(v->mutable_shape(), r[5]);
      break;
  }
}

void edit_environment(fb::Model* m, const uint8_t* r) {
  auto* types = m->mutable_environment()->mutable_node_types();
  fb::NodeType* nt = types->GetMutableObject(r[1] % types->size());
  switch (r[2] % 4) {
    case 0: {  // a consistent shorter state layout: the node type's vectors and its agent's
      shrink(nt->mutable_state(), r[5]);
      const auto n = nt->state()->size();
      flatbuffers::WriteScalar(reinterpret_cast<uint8_t*>(nt->mutable_standardization_mean()), n);
      flatbuffers::WriteScalar(reinterpret_cast<uint8_t*>(nt->mutable_standardization_std()), n);
      for (flatbuffers::uoffset_t i = 0; i < m->agents()->size(); ++i)
        if (m->agents()->Get(i)->node_type()->str() == nt->name()->str())
          flatbuffers::WriteScalar(
              reinterpret_cast<uint8_t*>(m->mutable_agents()->GetMutableObject(i)->mutable_state()), n);
      break;
    }
    case 1:
      shrink(nt->mutable_standardization_std(), r[5]);
      break;
    case 2:  // an earlier record may have shortened the stds to none
      if (nt->standardization_std()->size() > 0)
        nt->mutable_standardization_std()->Mutate(r[4] % nt->standardization_std()->size(),
                                                  static_cast<float>(new_int(1, r[5])) * 0.5f);
      break;
    default:
      shrink(m->mutable_robot_state(), r[5]);
      break;
  }
}

void edit_hyperparameter(fb::Model* m, const uint8_t* r) {
  fb::Hyperparameters* h = m->mutable_hyperparameters();
  switch (r[2] % 6) {
    case 0:
      (void)h->mutate_prediction_horizon(new_int(h->prediction_horizon(), r[5]));
      break;
    case 1:
      (void)h->mutate_maximum_history_length(new_int(h->maximum_history_length(), r[5]));
      break;
    case 2:
      (void)h->mutate_minimum_history_length(new_int(h->minimum_history_length(), r[5]));
      break;
    case 3:
      (void)h->mutate_latent_k(new_int(h->latent_k(), r[5]));
      break;
    case 4:
      (void)h->mutate_latent_n(new_int(h->latent_n(), r[5]));
      break;
    default:
      shrink(h->mutable_edge_addition_filter(), r[5]);
      break;
  }
}

void edit_agent(fb::AgentGraph* a, const uint8_t* r) {
  if (r[2] % 2 == 0 && a->edge_types()->size() > 0) {
    fb::EdgeType* e = a->mutable_edge_types()->GetMutableObject(r[3] % a->edge_types()->size());
    (void)e->mutate_neighbor_state_dim(new_int(e->neighbor_state_dim(), r[5]));
    return;
  }
  fb::MapEncoderSpec* spec = a->mutable_map_encoder();
  if (!spec) return;
  switch (r[3] % 4) {
    case 0:
      (void)spec->mutate_map_channels(new_int(spec->map_channels(), r[5]));
      break;
    case 1:
      edit_int_vector(spec->mutable_patch_size(), r[4], r[5]);
      break;
    case 2:
      (void)spec->mutate_heading_state_index(new_int(spec->heading_state_index(), r[5]));
      break;
    default:
      edit_int_vector(spec->mutable_kernel_sizes(), r[4], r[5]);
      break;
  }
}

// One 6-byte record: [kind, agent / node type, index, sub-kind, index, new value pick].
void apply(fb::Model* m, const uint8_t* r) {
  const auto n_agents = m->agents()->size();
  fb::AgentGraph* a = m->mutable_agents()->GetMutableObject(r[1] % n_agents);
  fb::Graph* g = graph_of(a, r[1] >> 4);
  switch (r[0] % 7) {
    case 0:
    case 1:
      if (g) edit_value(g, r);
      break;
    case 2:
      if (g) edit_op(g, r);
      break;
    case 3: {
      auto* tensors = m->mutable_tensors();
      edit_int_vector(tensors->GetMutableObject((r[2] | r[3] << 8) % tensors->size())->mutable_shape(), r[4], r[5]);
      break;
    }
    case 4:
      edit_environment(m, r);
      break;
    case 5:
      edit_hyperparameter(m, r);
      break;
    default:
      edit_agent(a, r);
      break;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const Seed& seed = seeds()[data[0] % seeds().size()];
  Bytes copy = seed.words;
  fb::Model* m = fb::GetMutableModel(copy.data());
  for (size_t at = 1; at + 6 <= size && at < 1 + 6 * 8; at += 6) apply(m, data + at);

  auto model = trajrt::Model::load_from_bytes(copy.data(), seed.size);
  if (!model.ok()) return 0;
  trajrt::fuzz::predict_once(*model);
  return 0;
}
