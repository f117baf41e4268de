// Regression tests for the findings of issue #16 ("a hostile model file passes the
// loader"): converted models with one value shape or op attr changed in place (the
// FlatBuffers verifier still passes) are refused at load, by the op kind's check
// (ops/src/<kind>_op.cpp) or the loader's static-shape rule, with a message naming the
// op, the value and both sizes. Before these checks each of them loaded and then wrote
// outside its buffers or divided by zero in predict.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "test_files.h"
#include "trajrt/model.h"
#include "trajrt/model_file.h"
#include "trajrt_generated.h"

namespace trajrt {
namespace {

using testing::Bytes;
using testing::model_path;
using testing::read_bytes;

class OpValidationTest : public ::testing::Test {
 protected:
  void load(const std::string& name) {
    bytes_ = read_bytes(model_path(name));
    ASSERT_FALSE(bytes_.empty()) << "missing " << model_path(name) << " (run the convert_models fixture)";
    ASSERT_TRUE(ModelFile::check_bytes(bytes_.data(), bytes_.size()).ok()) << name << " does not load unchanged";
  }
  fb::Graph* encoder() {
    return fb::GetMutableModel(bytes_.data())->mutable_agents()->GetMutableObject(0)->mutable_encoder();
  }

  // The shape of the encoder value named `name` (the test fails when there is none).
  flatbuffers::Vector<int32_t>* value_shape(const std::string& name) {
    auto* values = encoder()->mutable_values();
    for (flatbuffers::uoffset_t i = 0; i < values->size(); ++i)
      if (values->Get(i)->name()->str() == name) return values->GetMutableObject(i)->mutable_shape();
    ADD_FAILURE() << "no encoder value '" << name << "'";
    return nullptr;
  }
  fb::Op* first_op(fb::OpKind kind) {
    auto* ops = encoder()->mutable_ops();
    for (flatbuffers::uoffset_t i = 0; i < ops->size(); ++i)
      if (ops->Get(i)->kind() == kind) return ops->GetMutableObject(i);
    ADD_FAILURE() << "no encoder op of kind " << fb::EnumNameOpKind(kind);
    return nullptr;
  }
  void set_dims(const std::string& value, std::vector<int> dims) {
    auto* shape = value_shape(value);
    ASSERT_NE(shape, nullptr);
    ASSERT_EQ(shape->size(), dims.size()) << value;
    for (flatbuffers::uoffset_t i = 0; i < dims.size(); ++i) shape->Mutate(i, dims[i]);
  }

  // Refused with `code` by the loader and by Model::load_from_bytes, the message holding every needle.
  void expect_refused(StatusCode code, const std::vector<std::string>& needles) {
    const Status s = ModelFile::check_bytes(bytes_.data(), bytes_.size());
    ASSERT_FALSE(s.ok()) << "damaged model was accepted";
    EXPECT_EQ(s.code(), code) << s;
    for (const std::string& n : needles)
      EXPECT_NE(s.message().find(n), std::string::npos) << "lacks '" << n << "': " << s;
    EXPECT_FALSE(Model::load_from_bytes(bytes_.data(), bytes_.size()).ok());
  }

  Bytes bytes_;
};

// The role checks (graph/src/validate_roles.cpp) run before the per-op checks, so the files whose
// damage breaks a role input's size against the environment are refused there first, naming the
// value and both shapes; the op's own check of the same sizes is covered by tests/ops.
constexpr const char* kNeighbors = "PEDESTRIAN->PEDESTRIAN/neighbors_st";
constexpr const char* kJoint = "PEDESTRIAN->PEDESTRIAN/joint_history";

// eth_vel's edge encoder input: Concat [neighbors_st [8,6], node_history_st [8,6]] -> joint_history [8,12].
TEST_F(OpValidationTest, NeighborHistoryWithNoRowsIsRefused) {
  load("eth_vel");
  set_dims(kNeighbors, {0, 6});
  expect_refused(StatusCode::corrupt_model, {"neighbors_st' has shape [0, 6]", "zero dim"});
}

TEST_F(OpValidationTest, NeighborHistoryWithFewerRowsIsRefused) {
  load("eth_vel");
  set_dims(kNeighbors, {7, 6});
  expect_refused(StatusCode::corrupt_model, {"EdgeNeighbors value", "neighbors_st' has shape [7, 6]", "is [8, 6]"});
}

TEST_F(OpValidationTest, DynamicNeighborStateDimIsRefused) {
  load("eth_vel");
  set_dims(kNeighbors, {8, -1});
  expect_refused(StatusCode::corrupt_model, {"EdgeNeighbors value", "neighbors_st' has shape [8, -1]", "is [8, 6]"});
}

TEST_F(OpValidationTest, DynamicConditionSizeIsRefused) {  // the zx [89] -> [-1], on eth_vel's x [64]
  load("eth_vel");
  set_dims("x", {-1});
  expect_refused(StatusCode::corrupt_model, {"Condition value 'x' has shape [-1]", "fixed, non-zero size"});
}

TEST_F(OpValidationTest, DynamicJointHistoryLengthIsRefused) {
  load("eth_vel");
  set_dims(kJoint, {-1, 12});
  expect_refused(StatusCode::corrupt_model, {"joint_history'", "[-1,12]", "dynamic dim"});
}

TEST_F(OpValidationTest, DynamicJointHistoryWidthIsRefused) {
  load("eth_vel");
  set_dims(kJoint, {8, -1});
  expect_refused(StatusCode::corrupt_model, {"joint_history'", "[8,-1]", "dynamic dim"});
}

TEST_F(OpValidationTest, ConcatLeadingDimsAreComparedWithTheOutput) {
  load("eth_vel");
  set_dims(kJoint, {7, 12});  // both inputs [8,6]: the output's length disagrees with theirs
  expect_refused(StatusCode::corrupt_model,
                 {"Concat op", "input 0", "neighbors_st' [8,6]", "joint_history' [7,12]", "[7]"});
}

TEST_F(OpValidationTest, ConcatLastDimIsTheSumOfTheInputs) {
  load("eth_vel");
  set_dims(kJoint, {8, 11});
  // The Concat refuses it before the edge LSTM reads it.
  expect_refused(StatusCode::corrupt_model, {"Concat op", "joint_history' [8,11]", "sum of the input dims (12)"});
}

// int_ee_me's map encoder: Conv2d over the map patch.
TEST_F(OpValidationTest, ConvPaddingIsRefused) {
  load("int_ee_me");
  fb::Op* conv = first_op(fb::OpKind::Conv2d);
  ASSERT_NE(conv, nullptr);
  auto* attrs = const_cast<fb::Conv2dAttrs*>(conv->attrs_as_Conv2dAttrs());
  ASSERT_NE(attrs, nullptr);
  attrs->mutable_padding()->Mutate(0, 1);
  expect_refused(StatusCode::unsupported, {"Conv2d op", "padding [1,0]", "does not pad"});
}

TEST_F(OpValidationTest, ConvKernelLargerThanInputIsRefused) {
  load("int_ee_me");
  fb::Op* conv = first_op(fb::OpKind::Conv2d);
  ASSERT_NE(conv, nullptr);
  const int kh = conv->attrs_as_Conv2dAttrs()->kernel()->Get(0);
  auto* values = encoder()->mutable_values();
  auto* x = values->GetMutableObject(static_cast<flatbuffers::uoffset_t>(conv->inputs()->Get(0)))->mutable_shape();
  ASSERT_EQ(x->size(), 3u);
  x->Mutate(1, kh - 1);
  expect_refused(
      StatusCode::corrupt_model,
      {"MapPatch value 'map_patch' has shape [3, " + std::to_string(kh - 1) + ", ", "of the map encoder spec is"});
}

}  // namespace
}  // namespace trajrt
