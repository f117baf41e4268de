// Role values checked against the environment (graph/src/validate_roles.cpp): each
// crafted file below passes the FlatBuffers verifier (it is a converted model edited in
// place). Two loaded before this check and then wrote past a heap buffer under ASan: the
// EdgeNeighbors [7, 6] (neighbor_scratch) and the 1-dim state layout (history_std[1]).
// Others were refused already, by an op check that happens to read the same value (the
// history LSTM's input size, the Concat of the joint history), with a message about the
// op; this check names the role value and the size the environment implies, and does not
// depend on which op reads it. Each must be refused at load with such a message.
#include <gtest/gtest.h>

#include <initializer_list>
#include <string>

#include "test_files.h"
#include "trajrt/model.h"
#include "trajrt/model_file.h"
#include "trajrt_generated.h"

namespace trajrt {
namespace {

using testing::Bytes;
using testing::model_path;
using testing::read_bytes;

// Shortens a FlatBuffers vector in place: its length is the uoffset_t just before the
// elements, and a shorter vector still verifies (its elements stay inside the buffer).
template <typename T>
void shrink(flatbuffers::Vector<T>* v, flatbuffers::uoffset_t n) {
  ASSERT_LE(n, v->size());
  flatbuffers::WriteScalar(reinterpret_cast<uint8_t*>(v), n);
}

class ValidateRolesTest : public ::testing::Test {
 protected:
  void open(const std::string& name) {
    bytes_ = read_bytes(model_path(name));
    ASSERT_FALSE(bytes_.empty()) << "missing " << model_path(name) << " (run the convert_models fixture)";
    ASSERT_TRUE(ModelFile::check_bytes(bytes_.data(), bytes_.size()).ok()) << "the unedited model must load";
  }
  fb::Model* model() { return fb::GetMutableModel(bytes_.data()); }
  fb::AgentGraph* agent(flatbuffers::uoffset_t i = 0) { return model()->mutable_agents()->GetMutableObject(i); }
  // The first value of `g` with `role`.
  static fb::Value* value(fb::Graph* g, fb::ValueRole role) {
    for (flatbuffers::uoffset_t i = 0; i < g->values()->size(); ++i)
      if (g->values()->Get(i)->role() == role) return g->mutable_values()->GetMutableObject(i);
    return nullptr;
  }
  // Refused as a corrupt model, the message containing every needle.
  void expect_refused(std::initializer_list<std::string> needles) {
    const Status s = ModelFile::check_bytes(bytes_.data(), bytes_.size());
    ASSERT_EQ(s.code(), StatusCode::corrupt_model) << s;
    for (const std::string& n : needles)
      EXPECT_NE(s.message().find(n), std::string::npos) << "lacks '" << n << "': " << s;
    EXPECT_FALSE(Model::load_from_bytes(bytes_.data(), bytes_.size()).ok());
  }

  Bytes bytes_;
};

TEST_F(ValidateRolesTest, NodeHistoryWithOtherStateSize) {
  open("eth_vel");
  fb::Value* v = value(agent()->mutable_encoder(), fb::ValueRole::NodeHistory);
  ASSERT_NE(v, nullptr);
  ASSERT_EQ(v->shape()->size(), 2u);
  const int T = v->shape()->Get(0), D = v->shape()->Get(1);
  v->mutable_shape()->Mutate(1, D - 1);
  const std::string want = "[" + std::to_string(T) + ", " + std::to_string(D) + "]";
  expect_refused({"NodeHistory value '" + v->name()->str() + "'",
                  "[" + std::to_string(T) + ", " + std::to_string(D - 1) + "]", want});
}

TEST_F(ValidateRolesTest, EmptyNodeHistoryShape) {
  open("eth_vel");
  fb::Value* v = value(agent()->mutable_encoder(), fb::ValueRole::NodeHistory);
  ASSERT_NE(v, nullptr);
  shrink(v->mutable_shape(), 0);
  expect_refused({"NodeHistory value", "has shape []"});
}

TEST_F(ValidateRolesTest, NodeHistoryWithOtherLengthOrRank) {
  open("eth_vel");
  fb::Value* v = value(agent()->mutable_encoder(), fb::ValueRole::NodeHistory);
  ASSERT_NE(v, nullptr);
  const int T = v->shape()->Get(0);
  v->mutable_shape()->Mutate(0, T - 1);
  expect_refused({"NodeHistory", "maximum_history_length + 1 rows"});
  open("eth_vel");
  shrink(value(agent()->mutable_encoder(), fb::ValueRole::NodeHistory)->mutable_shape(), 1);
  expect_refused({"NodeHistory", "has shape [" + std::to_string(T) + "]"});
}

// The sizes issue #16 measured: neighbours [8, 6] edited to [0, 6], [7, 6] and [8, -1].
TEST_F(ValidateRolesTest, EdgeNeighborsDisagreeingWithNeighbourState) {
  for (int dim : {0, 1}) {
    for (int delta : {-1, 1}) {
      open("eth_vel");
      fb::Value* v = value(agent()->mutable_encoder(), fb::ValueRole::EdgeNeighbors);
      ASSERT_NE(v, nullptr);
      const int T = v->shape()->Get(0), D = v->shape()->Get(1);
      v->mutable_shape()->Mutate(dim, v->shape()->Get(dim) + delta);
      expect_refused({"EdgeNeighbors value '" + v->name()->str() + "'",
                      "[" + std::to_string(T) + ", " + std::to_string(D) + "]", "neighbour state"});
    }
  }
  open("eth_vel");
  value(agent()->mutable_encoder(), fb::ValueRole::EdgeNeighbors)->mutable_shape()->Mutate(0, 0);
  expect_refused({"neighbors_st' has shape [0, 6] with a zero dim"});
  open("eth_vel");
  value(agent()->mutable_encoder(), fb::ValueRole::EdgeNeighbors)->mutable_shape()->Mutate(1, -1);
  expect_refused({"EdgeNeighbors", ", -1]"});
}

TEST_F(ValidateRolesTest, NeighborStateDimDisagreeingWithNeighbourType) {
  open("eth_vel");
  fb::EdgeType* e = agent()->mutable_edge_types()->GetMutableObject(0);
  ASSERT_TRUE(e->mutate_neighbor_state_dim(e->neighbor_state_dim() + 1));
  expect_refused({"neighbor_state_dim " + std::to_string(e->neighbor_state_dim()), "state dims"});
}

// A 1-dim state: the front end writes the position's y scale, history_std[1].
TEST_F(ValidateRolesTest, OneDimStateLayout) {
  open("eth_vel");
  fb::NodeType* nt = model()->mutable_environment()->mutable_node_types()->GetMutableObject(0);
  shrink(nt->mutable_state(), 1);
  shrink(nt->mutable_standardization_mean(), 1);
  shrink(nt->mutable_standardization_std(), 1);
  for (flatbuffers::uoffset_t i = 0; i < model()->agents()->size(); ++i)
    if (agent(i)->node_type()->str() == nt->name()->str()) shrink(agent(i)->mutable_state(), 1);
  expect_refused({"node type '" + nt->name()->str() + "' state layout has 1 dims", "needs 2"});
}

TEST_F(ValidateRolesTest, NodeCurrentStateWithOtherStateSize) {
  open("eth_vel");
  fb::Value* v = value(agent()->mutable_decoder_initial(), fb::ValueRole::NodeCurrentState);
  ASSERT_NE(v, nullptr);
  v->mutable_shape()->Mutate(0, v->shape()->Get(0) + 1);
  expect_refused({"decoder_initial: NodeCurrentState value '" + v->name()->str() + "'", "state is ["});
}

TEST_F(ValidateRolesTest, RobotFutureDisagreeingWithRobotState) {
  open("robot");
  flatbuffers::uoffset_t a = 0;
  fb::Value* v = nullptr;
  for (flatbuffers::uoffset_t i = 0; i < model()->agents()->size() && !v; ++i)
    if ((v = value(agent(i)->mutable_encoder(), fb::ValueRole::RobotFuture))) a = i;
  ASSERT_NE(v, nullptr) << "the robot model reads no RobotFuture";
  ASSERT_EQ(v->shape()->size(), 2u);
  v->mutable_shape()->Mutate(1, v->shape()->Get(1) - 1);
  expect_refused({"RobotFuture value '" + v->name()->str() + "'", "robot state"});
  open("robot");
  fb::Value* present = value(agent(a)->mutable_encoder(), fb::ValueRole::RobotPresent);
  ASSERT_NE(present, nullptr);
  present->mutable_shape()->Mutate(0, present->shape()->Get(0) + 1);
  expect_refused({"RobotPresent value '" + present->name()->str() + "'", "robot state"});
}

TEST_F(ValidateRolesTest, MapPatchDisagreeingWithMapEncoderSpec) {
  open("int_ee_me");
  // Agent graphs are re-read after each open(): a pointer into the old bytes is stale.
  flatbuffers::uoffset_t i = 0;
  while (i < model()->agents()->size() && !agent(i)->map_encoder()) ++i;
  ASSERT_LT(i, model()->agents()->size()) << "int_ee_me has no map encoder";
  fb::MapEncoderSpec* spec = agent(i)->mutable_map_encoder();
  ASSERT_TRUE(spec->mutate_map_channels(spec->map_channels() + 1));
  expect_refused({"MapPatch value", "map encoder spec"});
  open("int_ee_me");
  fb::AgentGraph* a = agent(i);
  a->mutable_map_encoder()->mutable_patch_size()->Mutate(1, a->map_encoder()->patch_size()->Get(1) + 2);
  expect_refused({"MapPatch value", "map encoder spec"});
  open("int_ee_me");
  a = agent(i);
  ASSERT_TRUE(a->mutable_map_encoder()->mutate_heading_state_index(static_cast<int>(a->state()->size())));
  expect_refused({"heading_state_index", "state"});
  open("int_ee_me");
  agent(i)->mutable_map_encoder()->mutable_patch_size()->Mutate(0, -60);
  expect_refused({"patch_size entry -60"});
}

// Found by fuzz_model_mutate: int_ee_me's joint history [9, 12] edited to [0, 12] loaded,
// and the Concat writing it divided by zero.
TEST_F(ValidateRolesTest, ValueWithAZeroDim) {
  open("int_ee_me");
  fb::Value* v = nullptr;
  for (flatbuffers::uoffset_t i = 0; i < model()->agents()->size() && !v; ++i) {
    auto* values = agent(i)->mutable_encoder()->mutable_values();
    for (flatbuffers::uoffset_t k = 0; k < values->size() && !v; ++k)
      if (values->Get(k)->name()->str() == "PEDESTRIAN->PEDESTRIAN/joint_history") v = values->GetMutableObject(k);
  }
  ASSERT_NE(v, nullptr);
  v->mutable_shape()->Mutate(0, 0);
  expect_refused({"value 'PEDESTRIAN->PEDESTRIAN/joint_history' has shape [0, 12] with a zero dim"});
}

// The rules about which role values a graph reads together (validate_model.cpp,
// validate_robot_reads and the decoder requirements). Predictor::create refused these
// with corrupt_model before; they are the file's business, so load refuses them
// (docs/error_policy.md) and create only re-reads them as debug checks.
class RoleRulesTest : public ValidateRolesTest {
 protected:
  // The robot model's agent whose encoder reads the robot future.
  flatbuffers::uoffset_t robot_reader() {
    for (flatbuffers::uoffset_t i = 0; i < model()->agents()->size(); ++i)
      if (value(agent(i)->mutable_encoder(), fb::ValueRole::RobotFuture)) return i;
    ADD_FAILURE() << "the robot model reads no RobotFuture";
    return 0;
  }
  // Drops `role` from graph g: its value becomes an intermediate (role defaults stay stored).
  static void drop_role(fb::Graph* g, fb::ValueRole role) {
    fb::Value* v = value(g, role);
    ASSERT_NE(v, nullptr) << fb::EnumNameValueRole(role);
    ASSERT_TRUE(v->mutate_role(fb::ValueRole::Intermediate));
  }
};

TEST_F(RoleRulesTest, RobotPresentWithoutRobotFuture) {
  open("robot");
  drop_role(agent(robot_reader())->mutable_encoder(), fb::ValueRole::RobotFuture);
  expect_refused({"encoder reads RobotPresent without RobotFuture"});
}

TEST_F(RoleRulesTest, DecoderRobotStepWithoutEncoderRobotFuture) {
  open("robot");
  const flatbuffers::uoffset_t a = robot_reader();
  ASSERT_NE(value(agent(a)->mutable_decoder_step(), fb::ValueRole::RobotStep), nullptr);
  drop_role(agent(a)->mutable_encoder(), fb::ValueRole::RobotFuture);
  drop_role(agent(a)->mutable_encoder(), fb::ValueRole::RobotPresent);
  expect_refused({"decoder_step reads RobotStep but the encoder reads no RobotFuture"});
}

TEST_F(RoleRulesTest, RobotReaderWithoutRobotType) {
  open("robot");
  auto* robot_type = const_cast<flatbuffers::String*>(model()->environment()->robot_type());
  ASSERT_NE(robot_type, nullptr);
  ASSERT_GT(robot_type->size(), 0u);
  // An empty string in place: length 0 and its terminating zero.
  flatbuffers::WriteScalar(reinterpret_cast<uint8_t*>(robot_type), flatbuffers::uoffset_t{0});
  *const_cast<char*>(robot_type->c_str()) = '\0';
  expect_refused({"reads the robot but the environment names no robot_type"});
}

TEST_F(RoleRulesTest, DecoderInitialWithoutConditionOrCurrentState) {
  for (fb::ValueRole role : {fb::ValueRole::Condition, fb::ValueRole::NodeCurrentState}) {
    open("eth_vel");
    drop_role(agent()->mutable_decoder_initial(), role);
    expect_refused({"decoder_initial: has no graph input with role", fb::EnumNameValueRole(role)});
  }
}

}  // namespace
}  // namespace trajrt
