// Decoder bindings checked at Predictor::create (agent_runtime.cpp, bind_decoder): a
// converted model edited in place so that it still loads. Found by fuzz_model_mutate: a
// decoder step reading z while the initial decoder has no LatentSample input copied z
// from a null pointer at predict. It must be refused at create, naming both graphs.
#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "../graph/test_files.h"
#include "trajrt/model.h"
#include "trajrt/predictor.h"
#include "trajrt_generated.h"

namespace trajrt {
namespace {

TEST(DecoderBindings, StepLatentWithoutInitialLatentIsRefusedAtCreate) {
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
  ASSERT_TRUE(model.ok()) << "the edit must pass the loader to reach create: " << model.status();
  auto p = Predictor::create(std::shared_ptr<const Model>(std::move(*model)), PredictorOptions{});
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.status().code(), StatusCode::corrupt_model) << p.status();
  EXPECT_NE(p.status().message().find("reads a LatentSample input that graph"), std::string::npos) << p.status();
}

}  // namespace
}  // namespace trajrt
