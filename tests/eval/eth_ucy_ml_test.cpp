// The released models, run by trajrt from the raw ETH and hotel test data, give the
// published most-likely ADE/FDE (../shared/docs/published.md) within 0.005 m, and the
// argmax-z path the original gives on this machine kind.
#include <gtest/gtest.h>

#include "../graph/test_files.h"
#include "eth_ucy_reader.h"
#include "evaluation.h"

namespace trajrt::eval {
namespace {

struct Published {
  const char* model;
  const char* data;
  double ade, fde;
  double mlz_ade, mlz_fde;  // < 0: not published
};

class PublishedMl : public ::testing::TestWithParam<Published> {};

TEST_P(PublishedMl, WithinHalfACentimetre) {
  const Published& p = GetParam();
  auto model = Model::load(testing::model_path(p.model));
  ASSERT_TRUE(model.ok()) << model.status();
  auto scene = data::read_eth_ucy(std::string(TRAJRT_SHARED_DIR) + "/trajectron/raw/" + p.data,
                                  data::Derivative::central);
  ASSERT_TRUE(scene.ok()) << scene.status();
  PredictorOptions o;
  o.max_agents = scene->agents.size();
  o.max_neighbors = scene->agents.size();
  o.max_samples = 0;
  auto predictor = Predictor::create(*model, o);
  ASSERT_TRUE(predictor.ok()) << predictor.status();
  Prediction out = (*predictor)->make_prediction();
  EvalOptions options;
  options.bo20 = options.kde = false;
  EvalResult r;
  ASSERT_TRUE(evaluate_scene(**predictor, out, *scene, 0, options, r, nullptr, nullptr, 0, 0).ok());
  std::printf("%s: ML ADE %.5f FDE %.5f (published %.4f %.4f), argmax-z %.5f %.5f, n = %zu\n", p.model,
              r.ml_ade.mean(), r.ml_fde.mean(), p.ade, p.fde, r.mlz_ade.mean(), r.mlz_fde.mean(), r.n);
  EXPECT_NEAR(r.ml_ade.mean(), p.ade, 0.005);
  EXPECT_NEAR(r.ml_fde.mean(), p.fde, 0.005);
  if (p.mlz_ade >= 0) {
    EXPECT_NEAR(r.mlz_ade.mean(), p.mlz_ade, 0.0005);
    EXPECT_NEAR(r.mlz_fde.mean(), p.mlz_fde, 0.0005);
  }
}

INSTANTIATE_TEST_SUITE_P(
    EthHotel, PublishedMl,
    ::testing::Values(Published{"eth_attention_radius_3", "eth/test/biwi_eth.txt", 0.7052, 1.6764, 0.7507, 1.8024},
                      Published{"eth_vel", "eth/test/biwi_eth.txt", 0.7082, 1.6596, 0.7283, 1.7322},
                      Published{"hotel_attention_radius_3", "hotel/test/biwi_hotel.txt", 0.2162, 0.4615, -1, -1},
                      Published{"hotel_vel", "hotel/test/biwi_hotel.txt", 0.2180, 0.4578, -1, -1}),
    [](const ::testing::TestParamInfo<Published>& param) { return std::string(param.param.model); });

}  // namespace
}  // namespace trajrt::eval
