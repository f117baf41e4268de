// A decoder rule the loader checks (validate_model.cpp, validate_decoder_sizes), on a
// converted model edited in place. Found by fuzz_model_mutate: a decoder step reading z
// while the initial decoder has no LatentSample input copied z from a null pointer at
// predict. It is a fact of the file, so load refuses it (docs/error_policy.md), naming both graphs.
#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "../graph/test_files.h"
#include "trajrt/model.h"
#include "trajrt/predictor.h"
#include "trajrt_generated.h"

namespace trajrt {
namespace {

TEST(DecoderBindings, StepLatentWithoutInitialLatentIsRefusedAtLoad) {
  testing::Bytes bytes = testing::read_bytes(testing::model_path("eth_vel"));
  ASSERT_FALSE(bytes.empty()) << "run the convert_models fixture";
  fb::Graph* initial =
      fb::GetMutableModel(bytes.data())->mutable_agents()->GetMutableObject(0)->mutable_decoder_initial();
  bool edited = false;
  for (flatbuffers::uoffset_t i = 0; i < initial->values()->size(); ++i)
    if (initial->values()->Get(i)->role() == fb::ValueRole::LatentSample)
      edited = initial->mutable_values()->GetMutableObject(i)->mutate_role(fb::ValueRole::Intermediate);
  ASSERT_TRUE(edited) << "eth_vel's initial decoder reads z";
  auto model = Model::load_from_bytes(bytes.data(), bytes.size());
  ASSERT_FALSE(model.ok());
  EXPECT_EQ(model.status().code(), StatusCode::corrupt_model) << model.status();
  EXPECT_NE(model.status().message().find("decoder_step reads a LatentSample input that"), std::string::npos)
      << model.status();
  EXPECT_NE(model.status().message().find("decoder_initial does not have"), std::string::npos) << model.status();
}

}  // namespace
}  // namespace trajrt
