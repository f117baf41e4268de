// The ETH/UCY evaluation from Trajectron++'s processed environments (.pkl, read by
// tools/data/trajectron_pickle_reader.h) against the same evaluation from the raw
// text files (central derivative), on all five test sets with both released models.
//
// Why the two are not equal to the last bit, and what the test does about it:
//   * Agent order: the pickle keeps process_data.py's node order (pandas' quicksort
//     of the rows by frame, not reproducible), the raw reader orders by first
//     timestep then file order. The order picks the sampling streams (best-of-20)
//     and the order of neighbour sums, so the test puts the pickle's agents in the
//     raw reader's order first (agents matched by id).
//   * Centring: process_data.py subtracts pandas' mean, a pairwise float64 sum over
//     the rows in that quicksorted order; the raw reader sums in file order. The
//     positions differ by a constant < 1e-13 m per scene and the derivatives by its
//     rounding (trajectron_pickle_reader_test). That offset vanishes in the float32
//     network inputs (relative positions and standardized states round alike: the
//     predictions come out the same), but the ground truth the errors are measured
//     against keeps it.
// So, in the same agent order, ML and best-of-20 ADE/FDE agree to the ground truth's
// offset (~1e-15 m measured; 1e-12 m allowed) rather than to the last bit.
//
// eth, hotel and zara1 are compared whole; univ (25 k predictions) and zara2 (6 k) on
// a window of their timesteps (Case::window) to keep the suite short, whole with
// TRAJRT_PICKLE_FULL=1 in the environment.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <map>

#include "../graph/test_files.h"
#include "eth_ucy_reader.h"
#include "evaluation.h"
#include "trajectron_pickle_reader.h"

namespace trajrt::eval {
namespace {

constexpr double kGroundTruthOffset = 1e-12;  // m, see the top of the file

struct Case {
  const char* set;
  const char* model_kind;
  int window_begin = 0, window_end = 0;  // timesteps [begin, end) of every scene; 0, 0: whole
};

std::string shared(const std::string& rest) { return std::string(TRAJRT_SHARED_DIR) + "/trajectron/" + rest; }

// The raw scenes of a set, in the environment's scene order (sorted file names).
std::vector<data::OwnedScene> raw_scenes(const std::string& set) {
  const std::map<std::string, std::vector<std::string>> files = {{"eth", {"biwi_eth.txt"}},
                                                                 {"hotel", {"biwi_hotel.txt"}},
                                                                 {"univ", {"students001.txt", "students003.txt"}},
                                                                 {"zara1", {"crowds_zara01.txt"}},
                                                                 {"zara2", {"crowds_zara02.txt"}}};
  std::vector<data::OwnedScene> out;
  for (const std::string& f : files.at(set)) {
    auto s = data::read_eth_ucy(shared("raw/" + set + "/test/" + f), data::Derivative::central);
    EXPECT_TRUE(s.ok()) << s.status();
    if (s.ok()) out.push_back(std::move(s).value());
  }
  return out;
}

// Cuts `scene` to its timesteps [begin, end), rebased to 0 (agents outside dropped).
void cut_to_window(data::OwnedScene& scene, int begin, int end) {
  std::vector<data::OwnedAgent> kept;
  for (data::OwnedAgent& a : scene.agents) {
    const int from = std::max(begin, a.first_timestep), to = std::min(end, a.last_timestep() + 1);
    if (from >= to) continue;
    const auto row = [&](int t) { return a.states.begin() + static_cast<long>(t - a.first_timestep) * a.state_dim; };
    a.states = std::vector<double>(row(from), row(to));
    a.first_timestep = from - begin;
    kept.push_back(std::move(a));
  }
  scene.agents = std::move(kept);
  scene.rebuild_tracks();
}

// Both readers' scenes of a case, the pickle's agents in the raw reader's order,
// cut to the case's window unless TRAJRT_PICKLE_FULL is set.
void read_both(const Case& c, std::vector<data::OwnedScene>& pickled, std::vector<data::OwnedScene>& raw);

// Puts `scene`'s agents in `order`'s agent order (the same ids).
void reorder_like(data::OwnedScene& scene, const data::OwnedScene& order) {
  std::map<std::string, size_t> at;
  for (size_t i = 0; i < scene.agents.size(); ++i) at[scene.agents[i].id] = i;
  ASSERT_EQ(at.size(), order.agents.size());
  std::vector<data::OwnedAgent> agents;
  for (const data::OwnedAgent& a : order.agents) {
    ASSERT_TRUE(at.count(a.id)) << a.id;
    agents.push_back(std::move(scene.agents[at[a.id]]));
  }
  scene.agents = std::move(agents);
  scene.rebuild_tracks();
}

EvalResult evaluate(const std::shared_ptr<const Model>& model, const std::vector<data::OwnedScene>& scenes) {
  size_t max_agents = 1;
  for (const auto& s : scenes) max_agents = std::max(max_agents, s.agents.size());
  PredictorOptions o;
  o.max_agents = o.max_neighbors = max_agents;
  o.max_samples = 20;
  auto predictor = Predictor::create(model, o);
  EXPECT_TRUE(predictor.ok()) << predictor.status();
  Prediction out = (*predictor)->make_prediction();
  EvalOptions options;
  options.kde = false;
  EvalResult r;
  for (size_t i = 0; i < scenes.size(); ++i)
    EXPECT_TRUE(evaluate_scene(**predictor, out, scenes[i], i, options, r, nullptr, nullptr, 0, 0).ok());
  return r;
}

void read_both(const Case& c, std::vector<data::OwnedScene>& pickled, std::vector<data::OwnedScene>& raw) {
  auto p = data::read_trajectron_pickle(shared("processed/" + std::string(c.set) + "_test.pkl"));
  ASSERT_TRUE(p.ok()) << p.status();
  pickled = std::move(p).value();
  raw = raw_scenes(c.set);
  ASSERT_EQ(pickled.size(), raw.size());
  const char* full = std::getenv("TRAJRT_PICKLE_FULL");
  const bool cut = c.window_end > 0 && !(full && *full && std::string(full) != "0");
  for (size_t i = 0; i < raw.size(); ++i) {
    reorder_like(pickled[i], raw[i]);
    if (cut) {
      cut_to_window(pickled[i], c.window_begin, c.window_end);
      cut_to_window(raw[i], c.window_begin, c.window_end);
    }
  }
}

// Each case's model and both readers' scenes.
class PickleVsRaw : public ::testing::TestWithParam<Case> {
 protected:
  void SetUp() override {
    const Case& c = GetParam();
    auto m = Model::load(testing::model_path(std::string(c.set) + "_" + c.model_kind));
    ASSERT_TRUE(m.ok()) << m.status();
    model = *m;
    read_both(c, pickled, raw);
  }
  std::shared_ptr<const Model> model;
  std::vector<data::OwnedScene> pickled, raw;
};

TEST_P(PickleVsRaw, SameMlAndBestOf20) {
  const Case& c = GetParam();
  const EvalResult p = evaluate(model, pickled), r = evaluate(model, raw);
  ASSERT_EQ(p.n, r.n);
  EXPECT_GT(p.n, 300u);
  const std::pair<const char*, const MetricStats EvalResult::*> metrics[] = {{"ML ADE", &EvalResult::ml_ade},
                                                                             {"ML FDE", &EvalResult::ml_fde},
                                                                             {"bo20 ADE", &EvalResult::bo20_ade},
                                                                             {"bo20 FDE", &EvalResult::bo20_fde}};
  for (const auto& [name, field] : metrics) {
    const double a = (p.*field).mean(), b = (r.*field).mean();
    std::printf("%s_%s n %zu %s: pickle %.17g raw %.17g (|diff| %.3g)\n", c.set, c.model_kind, p.n, name, a, b,
                std::fabs(a - b));
    EXPECT_NEAR(a, b, kGroundTruthOffset) << name;
  }
}

// The predictions themselves (the most likely path and every latent mode's path) are
// the same floats from both readers, every 10th timestep of every scene.
TEST_P(PickleVsRaw, SamePredictions) {
  const Case& c = GetParam();
  size_t values = 0, differ = 0;
  for (size_t i = 0; i < raw.size(); ++i) {
    PredictorOptions o;
    o.max_agents = o.max_neighbors = raw[i].agents.size();
    auto predictor = Predictor::create(model, o);
    ASSERT_TRUE(predictor.ok()) << predictor.status();
    Prediction a = (*predictor)->make_prediction(), b = (*predictor)->make_prediction();
    PredictRequest request;
    request.all_modes = true;
    for (int t = 7; t < raw[i].timesteps; t += 10) {
      ASSERT_TRUE((*predictor)->predict(pickled[i].scene(), t, request, a).ok());
      ASSERT_TRUE((*predictor)->predict(raw[i].scene(), t, request, b).ok());
      ASSERT_EQ(a.num_agents(), b.num_agents()) << "t " << t;
      const size_t per_agent = static_cast<size_t>(a.horizon()) * 2 * static_cast<size_t>(a.latent_k() + 1);
      for (size_t k = 0; k < a.num_agents(); ++k) {
        std::vector<float> pa(a.most_likely(k), a.most_likely(k) + 2 * a.horizon());
        std::vector<float> pb(b.most_likely(k), b.most_likely(k) + 2 * b.horizon());
        for (int z = 0; z < a.latent_k(); ++z) {
          pa.insert(pa.end(), a.mode(k, z), a.mode(k, z) + 2 * a.horizon());
          pb.insert(pb.end(), b.mode(k, z), b.mode(k, z) + 2 * b.horizon());
        }
        values += per_agent;
        for (size_t v = 0; v < pa.size(); ++v) differ += pa[v] != pb[v];
      }
    }
  }
  std::printf("%s_%s: %zu of %zu predicted coordinates differ\n", c.set, c.model_kind, differ, values);
  EXPECT_GT(values, 0u);
  EXPECT_EQ(differ, 0u);
}

INSTANTIATE_TEST_SUITE_P(AllSets, PickleVsRaw,
                         ::testing::Values(Case{"eth", "vel"}, Case{"eth", "attention_radius_3"}, Case{"hotel", "vel"},
                                           Case{"hotel", "attention_radius_3"}, Case{"univ", "vel", 200, 240},
                                           Case{"univ", "attention_radius_3", 200, 240}, Case{"zara1", "vel"},
                                           Case{"zara1", "attention_radius_3"}, Case{"zara2", "vel", 300, 500},
                                           Case{"zara2", "attention_radius_3", 300, 500}),
                         [](const ::testing::TestParamInfo<Case>& param) {
                           return std::string(param.param.set) + "_" + param.param.model_kind;
                         });

}  // namespace
}  // namespace trajrt::eval
