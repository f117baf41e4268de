// Model loading on a real converted model (eth_vel): it loads, and every kind
// of damage is refused with a Status that says what is wrong, never a crash
// (the sanitizer build runs these too).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <iostream>
#include <random>
#include <utility>
#include <vector>

#include "test_files.h"
#include "trajrt/model_file.h"
#include "trajrt/model_graph.h"
#include "trajrt/schema_version.h"
#include "trajrt_generated.h"

namespace trajrt {
namespace {

using testing::Bytes;
using testing::model_path;
using testing::read_bytes;

class ModelLoaderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    original_ = read_bytes(model_path("eth_vel"));
    ASSERT_FALSE(original_.empty()) << "missing " << model_path("eth_vel") << " (run the convert_models fixture)";
    bytes_ = original_;
  }

  fb::Model* mutable_model() { return fb::GetMutableModel(bytes_.data()); }
  Status check() const { return ModelFile::check_bytes(bytes_.data(), bytes_.size()); }

  // Expects rejection with `code` and a message containing `needle`.
  void expect_rejected(StatusCode code, const std::string& needle) {
    const Status s = check();
    ASSERT_FALSE(s.ok()) << "damaged model was accepted";
    EXPECT_EQ(s.code(), code) << s;
    EXPECT_NE(s.message().find(needle), std::string::npos) << "message lacks '" << needle << "': " << s;
    // from_bytes runs the same checks on its own copy.
    auto loaded = Model::load_from_bytes(bytes_.data(), bytes_.size());
    EXPECT_FALSE(loaded.ok());
  }

  // Index of the first op of `kind` in the first agent's encoder.
  fb::Op* find_encoder_op(fb::OpKind kind) {
    auto* ops = mutable_model()->mutable_agents()->GetMutableObject(0)->mutable_encoder()->mutable_ops();
    for (flatbuffers::uoffset_t i = 0; i < ops->size(); ++i) {
      if (ops->Get(i)->kind() == kind) return ops->GetMutableObject(i);
    }
    return nullptr;
  }

  Bytes original_;
  Bytes bytes_;
};

TEST_F(ModelLoaderTest, LoadsFromFile) {
  auto model = Model::load(model_path("eth_vel"));
  ASSERT_TRUE(model.ok()) << model.status();
  const Model& m = **model;
  EXPECT_EQ(m.schema_version, kSchemaVersion);
  EXPECT_FLOAT_EQ(m.environment.dt, 0.4f);
  ASSERT_NE(m.graph().find_agent("PEDESTRIAN"), nullptr);
  EXPECT_EQ(m.graph().find_agent("VEHICLE"), nullptr);
  EXPECT_FLOAT_EQ(m.attention_radius("PEDESTRIAN", "PEDESTRIAN"), 3.0f);
  EXPECT_EQ(m.attention_radius("PEDESTRIAN", "NOBODY"), 0.0f);
  EXPECT_EQ(m.hyperparameters.prediction_horizon, 12);
  EXPECT_GT(m.inference_parameter_count(), 0u);
  EXPECT_GT(m.total_parameter_count(), m.inference_parameter_count());

  // Weights are views into the mapping, 64-byte aligned relative to the file.
  for (const TensorView& t : m.graph().tensors) {
    ASSERT_NE(t.data, nullptr) << t.name;
    const auto* p = reinterpret_cast<const uint8_t*>(t.data);
    EXPECT_GE(p, m.graph().file().data());
    EXPECT_LE(p + t.size * sizeof(float), m.graph().file().data() + m.graph().file().size());
    EXPECT_EQ(static_cast<size_t>(p - m.graph().file().data()) % kBufferAlignment, 0u) << t.name;
  }
  // Every op param points into Model::tensors.
  const AgentModel& ped = *m.graph().find_agent("PEDESTRIAN");
  for (const GraphDef* g : {&ped.encoder, &ped.decoder_initial, &ped.decoder_step}) {
    for (const OpNode& op : g->ops) {
      for (const TensorView* t : op.params) {
        EXPECT_GE(t, m.graph().tensors.data());
        EXPECT_LT(t, m.graph().tensors.data() + m.graph().tensors.size());
        EXPECT_FALSE(t->training_only);
      }
    }
  }
  EXPECT_GE(ped.encoder.find_output(ValueRole::LatentLogits), 0);
  EXPECT_GE(ped.decoder_step.find_input(ValueRole::DecoderHidden), 0);
}

TEST_F(ModelLoaderTest, LoadsFromBytes) {
  auto model = Model::load_from_bytes(bytes_.data(), bytes_.size());
  ASSERT_TRUE(model.ok()) << model.status();
  EXPECT_EQ((*model)->graph().tensors.size(), Model::load(model_path("eth_vel")).value()->graph().tensors.size());
  EXPECT_TRUE(check().ok()) << check();
}

TEST_F(ModelLoaderTest, MissingFileIsNotFound) {
  auto model = Model::load(testing::models_dir() + "/does_not_exist.trajrt");
  ASSERT_FALSE(model.ok());
  EXPECT_EQ(model.status().code(), StatusCode::not_found);
  EXPECT_NE(model.status().message().find("does_not_exist"), std::string::npos);
}

TEST_F(ModelLoaderTest, DirectoryIsRejected) {
  auto model = Model::load(testing::models_dir());
  ASSERT_FALSE(model.ok());
}

TEST_F(ModelLoaderTest, RejectsEveryPrefix) {
  for (size_t len = 0; len < original_.size(); ++len) {
    const Status s = ModelFile::check_bytes(original_.data(), len);
    ASSERT_FALSE(s.ok()) << "prefix of " << len << " bytes was accepted";
    ASSERT_EQ(s.code(), StatusCode::corrupt_model) << "prefix " << len << ": " << s;
  }
  EXPECT_NE(ModelFile::check_bytes(original_.data(), 3).message().find("truncated"), std::string::npos);
}

TEST_F(ModelLoaderTest, RejectsWrongIdentifier) {
  std::memcpy(bytes_.data() + 4, "ONNX", 4);
  expect_rejected(StatusCode::corrupt_model, "identifier 'ONNX'");
}

TEST_F(ModelLoaderTest, RejectsOtherSchemaVersion) {
  ASSERT_TRUE(mutable_model()->mutate_schema_version(kSchemaVersion + 1));
  expect_rejected(StatusCode::unsupported, "schema version " + std::to_string(kSchemaVersion + 1));
}

TEST_F(ModelLoaderTest, RejectsTensorShapeNotMatchingBuffer) {
  fb::Tensor* t = mutable_model()->mutable_tensors()->GetMutableObject(0);
  const std::string name = t->name()->str();
  t->mutable_shape()->Mutate(0, t->shape()->Get(0) + 1);
  expect_rejected(StatusCode::corrupt_model, "tensor 0 '" + name + "' shape [");
  expect_rejected(StatusCode::corrupt_model, "does not match its buffer size");
}

TEST_F(ModelLoaderTest, RejectsNegativeDim) {
  fb::Tensor* t = mutable_model()->mutable_tensors()->GetMutableObject(1);
  t->mutable_shape()->Mutate(0, -t->shape()->Get(0));
  expect_rejected(StatusCode::corrupt_model, "negative dim");
}

TEST_F(ModelLoaderTest, RejectsBufferIndexOutOfRange) {
  fb::Tensor* t = mutable_model()->mutable_tensors()->GetMutableObject(2);
  const uint32_t n = mutable_model()->buffers()->size();
  ASSERT_TRUE(t->mutate_buffer(n));
  expect_rejected(StatusCode::corrupt_model, "buffer " + std::to_string(n) + " out of range");
}

TEST_F(ModelLoaderTest, RejectsTensorOnWrongSizedBuffer) {
  // Point tensor 0 at the buffer of a tensor with a different element count.
  auto* tensors = mutable_model()->mutable_tensors();
  const auto bytes_of = [&](uint32_t b) { return mutable_model()->buffers()->Get(b)->data()->size(); };
  const uint32_t b0 = tensors->Get(0)->buffer();
  for (flatbuffers::uoffset_t i = 1; i < tensors->size(); ++i) {
    if (bytes_of(tensors->Get(i)->buffer()) != bytes_of(b0)) {
      ASSERT_TRUE(tensors->GetMutableObject(0)->mutate_buffer(tensors->Get(i)->buffer()));
      break;
    }
  }
  expect_rejected(StatusCode::corrupt_model, "does not match its buffer size");
}

TEST_F(ModelLoaderTest, RejectsMisalignedBuffer) {
  // Move a buffer's vector 4 bytes later inside its own bytes: the new length
  // word is the old first data word, so nothing outside the vector changes
  // and the only defect is the data start (64k + 4).
  const auto* buffers = mutable_model()->buffers();
  flatbuffers::uoffset_t index = 0;
  while (index < buffers->size() && (!buffers->Get(index)->data() || buffers->Get(index)->data()->size() < 8)) ++index;
  ASSERT_LT(index, buffers->size()) << "no buffer of 8 bytes or more";
  const fb::Buffer* buffer = buffers->Get(index);
  auto* table = reinterpret_cast<const flatbuffers::Table*>(buffer);
  auto* field = const_cast<uint8_t*>(table->GetAddressOf(fb::Buffer::VT_DATA));
  ASSERT_NE(field, nullptr);
  const auto offset = flatbuffers::ReadScalar<flatbuffers::uoffset_t>(field);
  uint8_t* data = field + offset + sizeof(flatbuffers::uoffset_t);
  const auto new_size = static_cast<flatbuffers::uoffset_t>(buffer->data()->size() - 4);
  flatbuffers::WriteScalar<flatbuffers::uoffset_t>(data, new_size);
  flatbuffers::WriteScalar<flatbuffers::uoffset_t>(field, offset + 4);
  expect_rejected(StatusCode::corrupt_model, "buffer " + std::to_string(index) + " data at file offset");
  expect_rejected(StatusCode::corrupt_model, "not 64-byte aligned");
}

TEST_F(ModelLoaderTest, RejectsOpInputNotProducedBefore) {
  // The encoder's first op reads a value that only a later op produces.
  auto* encoder = mutable_model()->mutable_agents()->GetMutableObject(0)->mutable_encoder();
  const fb::Op* last = encoder->ops()->Get(encoder->ops()->size() - 1);
  const int later = last->outputs()->Get(0);
  fb::Op* first = encoder->mutable_ops()->GetMutableObject(0);
  const std::string name = first->name()->str();
  first->mutable_inputs()->Mutate(0, later);
  expect_rejected(StatusCode::corrupt_model, "op '" + name + "' input 0 refers to value " + std::to_string(later));
  expect_rejected(StatusCode::corrupt_model, "not produced before it");
}

TEST_F(ModelLoaderTest, RejectsValueIndexOutOfRange) {
  fb::Op* op = find_encoder_op(fb::OpKind::Linear);
  ASSERT_NE(op, nullptr);
  op->mutable_outputs()->Mutate(0, 100000);
  expect_rejected(StatusCode::corrupt_model, "output 0 refers to value 100000 out of range");
}

// One rule, one place (docs/error_policy.md): an EdgeNeighbors value must name one of its
// agent's edge types. The loader refuses it, so neither predictor (offline or online) sees it.
TEST_F(ModelLoaderTest, RejectsEdgeNeighborsNamingNoEdgeType) {
  auto* values = mutable_model()->mutable_agents()->GetMutableObject(0)->mutable_encoder()->mutable_values();
  fb::Value* edge = nullptr;
  for (flatbuffers::uoffset_t i = 0; i < values->size(); ++i)
    if (values->Get(i)->role() == fb::ValueRole::EdgeNeighbors) edge = values->GetMutableObject(i);
  ASSERT_NE(edge, nullptr) << "eth_vel's encoder has no EdgeNeighbors input";
  ASSERT_TRUE(edge->mutate_edge_type(7));
  expect_rejected(StatusCode::corrupt_model, "(EdgeNeighbors) edge_type 7 out of range");
}

// The Unicycle rule lives in the loader only: its initializer reads [x, heading].
TEST(ModelLoaderUnicycle, RejectsInitializerNotReadingTheHeading) {
  Bytes bytes = read_bytes(model_path("int_ee"));
  ASSERT_FALSE(bytes.empty()) << "missing " << model_path("int_ee");
  ASSERT_TRUE(ModelFile::check_bytes(bytes.data(), bytes.size()).ok());
  fb::AgentGraph* agent = fb::GetMutableModel(bytes.data())->mutable_agents()->GetMutableObject(0);
  ASSERT_EQ(agent->dynamics()->kind(), fb::DynamicsKind::Unicycle);
  auto* values = agent->mutable_dynamics()->mutable_initializer()->mutable_values();
  bool found = false;
  for (flatbuffers::uoffset_t i = 0; i < values->size(); ++i) {
    if (values->Get(i)->role() != fb::ValueRole::VelocityHeading) continue;
    ASSERT_TRUE(values->GetMutableObject(i)->mutate_role(fb::ValueRole::Intermediate));
    found = true;
  }
  ASSERT_TRUE(found) << "int_ee's Unicycle initializer reads no VelocityHeading";
  const Status s = ModelFile::check_bytes(bytes.data(), bytes.size());
  EXPECT_EQ(s.code(), StatusCode::corrupt_model) << s;
  EXPECT_NE(s.message().find("dynamics initializer"), std::string::npos) << s;
  EXPECT_NE(s.message().find("VelocityHeading"), std::string::npos) << s;
}

TEST_F(ModelLoaderTest, RejectsTrainingOnlyParam) {
  const auto* tensors = mutable_model()->tensors();
  uint32_t training = tensors->size();
  for (flatbuffers::uoffset_t i = 0; i < tensors->size(); ++i) {
    if (tensors->Get(i)->training_only()) {
      training = i;
      break;
    }
  }
  ASSERT_LT(training, tensors->size()) << "eth_vel has training-only tensors (q(z|x,y))";
  fb::Op* op = find_encoder_op(fb::OpKind::Linear);
  ASSERT_NE(op, nullptr);
  op->mutable_params()->Mutate(0, training);
  expect_rejected(StatusCode::corrupt_model, "training-only tensor");
}

TEST_F(ModelLoaderTest, RejectsParamIndexOutOfRange) {
  fb::Op* op = find_encoder_op(fb::OpKind::LSTM);
  ASSERT_NE(op, nullptr);
  op->mutable_params()->Mutate(1, 1u << 30);
  expect_rejected(StatusCode::corrupt_model, "param 1 refers to tensor");
}

TEST_F(ModelLoaderTest, RejectsLinearWeightNotMatchingAttrs) {
  fb::Op* op = find_encoder_op(fb::OpKind::Linear);
  ASSERT_NE(op, nullptr);
  auto* attrs = const_cast<fb::LinearAttrs*>(op->attrs_as_LinearAttrs());
  ASSERT_NE(attrs, nullptr);
  const std::string name = op->name()->str();
  ASSERT_TRUE(attrs->mutate_out_features(attrs->out_features() + 1));
  expect_rejected(StatusCode::corrupt_model, "Linear op '" + name + "' weight");
  expect_rejected(StatusCode::corrupt_model, "does not match attrs in");
}

TEST_F(ModelLoaderTest, RejectsLstmParamShape) {
  fb::Op* op = find_encoder_op(fb::OpKind::LSTM);
  ASSERT_NE(op, nullptr);
  auto* attrs = const_cast<fb::LstmAttrs*>(op->attrs_as_LstmAttrs());
  ASSERT_TRUE(attrs->mutate_hidden_size(attrs->hidden_size() * 2));
  expect_rejected(StatusCode::corrupt_model, "W_ih");
}

TEST_F(ModelLoaderTest, RejectsWrongParamCount) {
  // Shorten a Linear op's params vector from [W, b] to [W] by rewriting its length word.
  fb::Op* op = find_encoder_op(fb::OpKind::Linear);
  ASSERT_NE(op, nullptr);
  ASSERT_EQ(op->params()->size(), 2u);
  auto* length = const_cast<uint8_t*>(reinterpret_cast<const uint8_t*>(op->params()));
  flatbuffers::WriteScalar<flatbuffers::uoffset_t>(length, 1);
  expect_rejected(StatusCode::corrupt_model, "Linear op '" + op->name()->str() + "' expects 2 params, has 1");
}

TEST_F(ModelLoaderTest, RejectsAttrsOfWrongKind) {
  fb::Op* op = find_encoder_op(fb::OpKind::LSTM);
  ASSERT_NE(op, nullptr);
  ASSERT_TRUE(op->mutate_kind(fb::OpKind::GRUCell));
  expect_rejected(StatusCode::corrupt_model, "has no GruCellAttrs attrs");
  bytes_ = original_;
  op = find_encoder_op(fb::OpKind::LSTM);
  ASSERT_TRUE(op->mutate_kind(fb::OpKind::Relu));
  expect_rejected(StatusCode::corrupt_model, "takes no attrs, has LstmAttrs");
}

TEST_F(ModelLoaderTest, RejectsUnknownOpKind) {
  // Not a Linear op: kind 0 is the default, which FlatBuffers does not store (so cannot mutate).
  fb::Op* op = find_encoder_op(fb::OpKind::LSTM);
  ASSERT_NE(op, nullptr);
  ASSERT_TRUE(op->mutate_kind(static_cast<fb::OpKind>(200)));
  expect_rejected(StatusCode::unsupported, "unknown kind 200");
}

TEST_F(ModelLoaderTest, RejectsBadHyperparameters) {
  ASSERT_TRUE(mutable_model()->mutable_hyperparameters()->mutate_prediction_horizon(0));
  expect_rejected(StatusCode::corrupt_model, "prediction_horizon = 0");
  bytes_ = original_;
  ASSERT_TRUE(mutable_model()->mutable_hyperparameters()->mutate_latent_k(2000));
  expect_rejected(StatusCode::corrupt_model, "latent_k");
  bytes_ = original_;  // 11^3 = 1331 joint latent modes, more than the decoder enumerates
  ASSERT_TRUE(mutable_model()->mutable_hyperparameters()->mutate_latent_n(3));
  ASSERT_TRUE(mutable_model()->mutable_hyperparameters()->mutate_latent_k(11));
  expect_rejected(StatusCode::corrupt_model, "latent_k^latent_n = 11^3 joint latent modes exceed 1024");
}

// The option values the original code cannot run at inference are refused by name, each in
// a model file the converter would not write (crafted from converted ones).
class RefusesUnrunnableOptions : public ModelLoaderTest {
 protected:
  void use(const std::string& name) {
    original_ = read_bytes(model_path(name));
    ASSERT_FALSE(original_.empty()) << "missing " << model_path(name) << " (run the convert_models fixture)";
    bytes_ = original_;
    ASSERT_TRUE(check().ok()) << check();
  }
  fb::Hyperparameters* hp() { return mutable_model()->mutable_hyperparameters(); }
  void expect_no_reference(const std::string& option) {
    expect_rejected(StatusCode::unsupported, option);
    EXPECT_NE(check().message().find("the original Trajectron++ code cannot run at inference"), std::string::npos)
        << check();
    bytes_ = original_;
  }
};

TEST_F(RefusesUnrunnableOptions, GmmComponentsAboveOne) {
  ASSERT_TRUE(hp()->mutate_gmm_components(2));
  expect_no_reference("gmm_components = 2");
}

TEST_F(RefusesUnrunnableOptions, DynamicEdgesFalse) {
  ASSERT_TRUE(hp()->mutate_dynamic_edges(false));
  expect_no_reference("dynamic_edges false");
}

TEST_F(RefusesUnrunnableOptions, AttentionWithUnequalEdgeDims) {
  ASSERT_TRUE(hp()->mutate_enc_rnn_dim_edge(24));
  expect_no_reference("attention with enc_rnn_dim_edge = 24 != enc_rnn_dim_edge_influence = 32");
}

TEST_F(RefusesUnrunnableOptions, MaxStateCombine) {
  use("ped_mean");  // Sum is the schema default and not stored, Mean is
  ASSERT_EQ(hp()->edge_state_combine(), fb::EdgeStateCombine::Mean);
  ASSERT_TRUE(hp()->mutate_edge_state_combine(fb::EdgeStateCombine::Max));
  expect_no_reference("edge_state_combine Max");
}

TEST_F(RefusesUnrunnableOptions, SumMeanMaxInfluenceCombine) {
  use("ped_birnn");
  for (auto c : {fb::EdgeInfluenceCombine::Sum, fb::EdgeInfluenceCombine::Mean, fb::EdgeInfluenceCombine::Max}) {
    ASSERT_TRUE(hp()->mutate_edge_influence_combine(c));
    expect_no_reference(std::string("edge_influence_combine ") + fb::EnumNameEdgeInfluenceCombine(c));
  }
}

TEST_F(RefusesUnrunnableOptions, SumMeanMaxInfluenceOps) {
  use("ped_birnn");
  for (auto kind : {fb::OpKind::Sum, fb::OpKind::Mean, fb::OpKind::Max}) {
    fb::Op* stack = find_encoder_op(fb::OpKind::Stack);
    ASSERT_NE(stack, nullptr);
    ASSERT_TRUE(stack->mutate_kind(kind));
    expect_rejected(StatusCode::unsupported, std::string("is an edge-influence combine ") + fb::EnumNameOpKind(kind));
    bytes_ = original_;
  }
}

TEST_F(RefusesUnrunnableOptions, EdgeOptionsCountOnlyWithEdgeEncoding) {
  use("ped_noedge_h8");  // no edge encoder: the original never reads these
  ASSERT_TRUE(hp()->mutate_dynamic_edges(false));
  EXPECT_TRUE(check().ok()) << check();
}

TEST_F(ModelLoaderTest, RejectsStackOfWrongShape) {
  original_ = read_bytes(model_path("ped_birnn"));
  bytes_ = original_;
  fb::Op* stack = find_encoder_op(fb::OpKind::Stack);
  ASSERT_NE(stack, nullptr);
  auto* values = mutable_model()->mutable_agents()->GetMutableObject(0)->mutable_encoder()->mutable_values();
  auto* shape = values->GetMutableObject(stack->outputs()->Get(0))->mutable_shape();
  ASSERT_EQ(shape->size(), 2u);
  shape->Mutate(0, shape->Get(0) + 1);
  expect_rejected(StatusCode::corrupt_model, "is not [1, D]");
}

TEST_F(ModelLoaderTest, RejectsBadEnvironment) {
  auto* env = mutable_model()->mutable_environment();
  env->mutable_node_types()->GetMutableObject(0)->mutable_standardization_std()->Mutate(1, 0.0f);
  expect_rejected(StatusCode::corrupt_model, "standardization std 1");
  bytes_ = original_;
  ASSERT_TRUE(mutable_model()->mutable_environment()->mutate_dt(-0.4f));
  expect_rejected(StatusCode::corrupt_model, "dt");
  bytes_ = original_;
  ASSERT_TRUE(mutable_model()->mutable_environment()->mutable_attention_radii()->GetMutableObject(0)->mutate_radius(0));
  expect_rejected(StatusCode::corrupt_model, "attention radius");
}

TEST_F(ModelLoaderTest, RejectsRandomBytes) {
  std::mt19937 rng(1234);
  for (int trial = 0; trial < 2000; ++trial) {
    const size_t size = 64 * (1 + rng() % 64);
    Bytes junk(size);
    for (size_t i = 0; i < size; ++i) junk[i] = static_cast<uint8_t>(rng());
    if (trial % 2 == 0) std::memcpy(junk.data() + 4, "TRJT", 4);  // get past the identifier check
    if (trial % 4 == 0) {
      // A plausible root offset, so the verifier has a table to chew on.
      flatbuffers::WriteScalar<flatbuffers::uoffset_t>(junk.data(), 8 + 4 * (rng() % 16));
    }
    ASSERT_FALSE(ModelFile::check_bytes(junk.data(), size).ok()) << "trial " << trial;
  }
}

TEST_F(ModelLoaderTest, SurvivesRandomMutationsOfMetadata) {
  // Flip bytes in the part of the file before the first weight buffer (the
  // tables), many times: each result is either accepted or refused, never a
  // crash or sanitizer report. Accepted ones must also build a Model.
  size_t metadata_end = original_.size();
  const fb::Model* root = fb::GetModel(original_.data());
  for (const fb::Buffer* b : *root->buffers()) {
    if (b->data() && b->data()->size() > 0) {
      metadata_end = std::min(metadata_end, static_cast<size_t>(b->data()->Data() - original_.data()));
    }
  }
  ASSERT_GT(metadata_end, 8u);
  std::mt19937 rng(42);
  int rejected = 0;
  const int trials = 3000;
  for (int trial = 0; trial < trials; ++trial) {
    // Mutate in place and undo afterwards: no 0.5 MB copy per trial.
    std::vector<std::pair<size_t, uint8_t>> undo;
    const int flips = 1 + static_cast<int>(rng() % 4);
    for (int f = 0; f < flips; ++f) {
      const size_t pos = 8 + rng() % (metadata_end - 8);
      undo.emplace_back(pos, bytes_[pos]);
      bytes_[pos] = static_cast<uint8_t>(rng());
    }
    const Status s = check();
    if (s.ok()) {
      auto model = Model::load_from_bytes(bytes_.data(), bytes_.size());
      EXPECT_TRUE(model.ok()) << "trial " << trial << ": check_bytes accepted but load failed: " << model.status();
    } else {
      ++rejected;
      EXPECT_FALSE(s.message().empty());
    }
    for (auto it = undo.rbegin(); it != undo.rend(); ++it) bytes_[it->first] = it->second;
  }
  EXPECT_GT(rejected, 0);
  RecordProperty("rejected", rejected);
  std::cout << rejected << " of " << trials << " mutated files rejected\n";
}

}  // namespace
}  // namespace trajrt
