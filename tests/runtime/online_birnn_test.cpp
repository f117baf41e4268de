// The bi-rnn edge influence in the incremental online mode (runtime/src/online_birnn.h).
// No online golden exists for it, so the incremental x is checked against an independent
// composition: the incremental per-edge-type encodings (OnlinePredictor::edge_encoding,
// the carried edge LSTMs the released models' online goldens test), ordered as the
// original's Counter orders them (simulated here from which edge LSTMs stepped), fed
// through the model's own bi-rnn LSTM op in a separate offline graph of exactly that many
// steps from a zero state; no edge type: zeros.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "../graph/test_files.h"
#include "graph_executor.h"
#include "online_stream.h"
#include "test_scenes.h"
#include "trajrt/online_predictor.h"

namespace trajrt {
namespace {

struct FreeArena {
  void operator()(unsigned char* p) const { std::free(p); }
};

// The model's bi-rnn op (an LSTM reading a Stack) run offline on n stacked encodings,
// one graph per n = 1..E, one row.
class BiRnnReference {
 public:
  explicit BiRnnReference(const AgentModel& agent) {
    const GraphDef& g = agent.encoder;
    for (const OpNode& op : g.ops)
      if (op.kind == OpKind::LSTM && std::get<LstmAttrs>(op.attrs).bidirectional)
        for (const OpNode& s : g.ops)
          if (s.kind == OpKind::Stack && s.outputs[0] == op.inputs[0]) lstm_ = &op, stack_inputs_ = s.inputs.size();
    if (!lstm_) return;
    const auto& a = std::get<LstmAttrs>(lstm_->attrs);
    D_ = static_cast<size_t>(a.input_size);
    out_ = static_cast<size_t>(g.values[static_cast<size_t>(lstm_->outputs[0])].shape[0]);
    graphs_.resize(stack_inputs_);
    for (size_t n = 1; n <= stack_inputs_; ++n) build(n);
  }
  bool ok() const { return lstm_ && !graphs_.empty() && graphs_.back().ex; }
  size_t out_size() const { return out_; }
  size_t stack_inputs() const { return stack_inputs_; }

  // The influence of encodings enc[0..n) in that order (n = 0: zeros).
  std::vector<float> run(const std::vector<const float*>& enc) {
    if (enc.empty()) return std::vector<float>(out_, 0.f);
    Graph& gr = graphs_[enc.size() - 1];
    for (size_t k = 0; k < enc.size(); ++k) std::copy(enc[k], enc[k] + D_, gr.ex->value(static_cast<int>(k)));
    gr.ex->run(1, nullptr);
    const float* o = gr.ex->value(static_cast<int>(enc.size()) + 1);
    return std::vector<float>(o, o + out_);
  }

 private:
  struct Graph {
    std::unique_ptr<GraphDef> def;
    std::unique_ptr<GraphExecutor> ex;
    std::unique_ptr<unsigned char, FreeArena> arena;
  };
  void build(size_t n) {
    auto def = std::make_unique<GraphDef>();
    def->name = "bi-rnn reference";
    for (size_t k = 0; k < n; ++k) {
      def->values.push_back({"enc" + std::to_string(k), {static_cast<int>(D_)}, ValueRole::Intermediate, -1});
      def->inputs.push_back(static_cast<int>(k));
    }
    def->values.push_back({"seq", {static_cast<int>(n), static_cast<int>(D_)}, ValueRole::Intermediate, -1});
    def->values.push_back({"influence", {static_cast<int>(out_)}, ValueRole::Intermediate, -1});
    def->outputs = {static_cast<int>(n) + 1};
    OpNode stack;
    stack.kind = OpKind::Stack;
    stack.inputs = def->inputs;
    stack.outputs = {static_cast<int>(n)};
    OpNode lstm = *lstm_;
    lstm.inputs = {static_cast<int>(n)};
    lstm.outputs = {static_cast<int>(n) + 1};
    std::get<LstmAttrs>(lstm.attrs).start = LstmStart::Zero;
    def->ops = {stack, lstm};
    Graph& gr = graphs_[n - 1];
    gr.def = std::move(def);
    gr.ex = std::make_unique<GraphExecutor>();
    if (!gr.ex->prepare(*gr.def, 1, *kernels::select_kernels()).ok()) {
      gr.ex.reset();
      return;
    }
    gr.arena.reset(static_cast<unsigned char*>(std::aligned_alloc(64, (gr.ex->arena_bytes() + 64) / 64 * 64)));
    gr.ex->bind(gr.arena.get());
  }
  const OpNode* lstm_ = nullptr;
  size_t stack_inputs_ = 0, D_ = 0, out_ = 0;
  std::vector<Graph> graphs_;
};

// The original's Counter of edge types, per agent id, from what the stream shows: an edge
// type is in it while its edge LSTM steps (has neighbours); one that stops is dropped, one
// that starts goes to the end (several at once: model order); a step the agent was not
// predicted (kept after leaving) has none.
class CounterOrder {
 public:
  const std::vector<int>& update(const OnlinePredictor& online, size_t scene_index, int t, size_t n_edges) {
    const std::string id(online.agent_id(scene_index));
    Track& tr = tracks_[id];
    if (online.history_lstm_steps(scene_index) == 1) tr = Track{};  // a fresh node model
    if (tr.last_t != t - 1) tr.order.clear();
    tr.steps.resize(n_edges, 0);
    std::vector<int> kept;
    std::vector<unsigned char> present(n_edges, 0);
    for (size_t e = 0; e < n_edges; ++e) {
      const int now = online.edge_lstm_steps(scene_index, e);
      present[e] = now > tr.steps[e];
      tr.steps[e] = now;
    }
    for (int e : tr.order)
      if (present[static_cast<size_t>(e)]) kept.push_back(e);
    for (size_t e = 0; e < n_edges; ++e)
      if (present[e] && std::find(kept.begin(), kept.end(), static_cast<int>(e)) == kept.end())
        kept.push_back(static_cast<int>(e));
    tr.order = kept;
    tr.last_t = t;
    return tr.order;
  }
  const std::vector<int>& order(const std::string& id) { return tracks_[id].order; }

 private:
  struct Track {
    std::vector<int> order;
    std::vector<int> steps;
    int last_t = -2;
  };
  std::map<std::string, Track> tracks_;
};

struct StreamCheck {
  double max_err = 0;
  size_t rows_by_count[3] = {0, 0, 0};  // agent-steps with 0, 1, >= 2 edge types
  size_t compared = 0;
};

// One step's predicted agents: x's influence part against the reference over the Counter's order.
void check_step(const OnlinePredictor& online, const Prediction& out, int t, BiRnnReference& ref, CounterOrder& counter,
                StreamCheck& check) {
  for (size_t b = 0; b < out.num_agents(); ++b) {
    const size_t i = out.agent(b).scene_index;
    const std::vector<int>& order = counter.update(online, i, t, ref.stack_inputs());
    std::vector<const float*> enc;
    for (int e : order) enc.push_back(online.edge_encoding(i, static_cast<size_t>(e)));
    for (const float* p : enc) ASSERT_NE(p, nullptr) << "t=" << t;
    const std::vector<float> want = ref.run(enc);
    const float* x = out.condition(b);
    for (size_t j = 0; j < want.size(); ++j) {
      const double err = std::fabs(double(x[j]) - double(want[j]));
      check.max_err = std::max(check.max_err, std::isnan(err) ? INFINITY : err);
    }
    ++check.rows_by_count[std::min<size_t>(order.size(), 2)];
    ++check.compared;
  }
}

// An incremental OnlinePredictor on a bi-rnn model whose every step's x is checked.
struct CheckedStream {
  std::shared_ptr<const Model> model;
  std::unique_ptr<BiRnnReference> ref;
  std::unique_ptr<OnlinePredictor> online;
  Prediction out;
  PredictRequest request;
  CounterOrder counter;
  StreamCheck check;

  void open(const char* name) {
    auto m = Model::load(testing::model_path(name));
    ASSERT_TRUE(m.ok()) << m.status();
    model = *m;
    ref = std::make_unique<BiRnnReference>(model->graph().agents[0]);
    ASSERT_TRUE(ref->ok());
    OnlineOptions oo;
    oo.encoder = OnlineEncoder::incremental;
    oo.max_agents = 64;
    oo.max_samples = 0;
    online = std::make_unique<OnlinePredictor>(model, oo);
    ASSERT_TRUE(online->status().ok()) << online->status();
    out = online->make_prediction();
    request.keep_condition = true;
  }
  void step(int t, const std::vector<FrameAgent>& frame) {
    ASSERT_TRUE(online->step(t, Frame{frame.data(), frame.size()}).ok()) << t;
    ASSERT_TRUE(online->predict(request, out).ok()) << t;
    check_step(*online, out, t, *ref, counter, check);
  }
};

// (a) ped_birnn (one edge type) on the ETH test stream.
TEST(OnlineBiRnn, EthStreamEqualsTheBiRnnOpOverThisStepsEdgeTypes) {
  CheckedStream s;
  s.open("ped_birnn");
  if (HasFatalFailure()) return;
  auto owned = data::read_eth_ucy(testing::raw_eth_path(), data::Derivative::central, 0.4);
  ASSERT_TRUE(owned.ok());
  const Scene scene = owned->scene();
  std::vector<FrameAgent> frame;
  for (int t = 0; t < testing::scene_end(scene); ++t) {
    testing::frame_at(scene, t, false, frame);
    s.step(t, frame);
    if (HasFatalFailure()) return;
  }
  const StreamCheck& check = s.check;
  std::printf("ped_birnn incremental: %zu agent-steps (%zu without neighbours), max |x_influence - reference| %.3e\n",
              check.compared, check.rows_by_count[0], check.max_err);
  EXPECT_GT(check.rows_by_count[0], 100u);  // both the zero influence and the LSTM path are seen
  EXPECT_GT(check.rows_by_count[1], 1000u);
  EXPECT_LE(check.max_err, 1e-6);
}

// (b) Two edge types (a synthetic seeded-random model, tests/data/birnn_two_edge_types):
// PEDESTRIAN->PEDESTRIAN is edge type 0, PEDESTRIAN->CYCLIST 1. Agent "p0" meets a cyclist
// first (order [1]), then a pedestrian ([1, 0]: the Counter appends, against the model
// order), loses the cyclist ([0]), meets it again ([0, 1]); "p2" starts with both at once
// (model order [0, 1]).
struct Scripted {
  std::string id, type;
  double x, y;
};
std::vector<Scripted> scripted_frame(int t) {
  std::vector<Scripted> f;
  const double x = 0.1 * t;
  f.push_back({"p0", "PEDESTRIAN", x, 0});
  f.push_back({"p1", "PEDESTRIAN", x, t < 3 ? 10.0 : 1.5});
  f.push_back({"c1", "CYCLIST", t < 6 ? x + 1 : (t < 8 ? x + 50 : x + 1), t < 6 ? 0.5 : -0.5});
  if (t >= 10) f.push_back({"p2", "PEDESTRIAN", x, 1.0});
  return f;
}

TEST(OnlineBiRnn, TwoEdgeTypesRunInTheCountersOrder) {
  CheckedStream s;
  s.open("birnn_two_edge_types");
  if (HasFatalFailure()) return;
  const AgentModel& ped = s.model->graph().agents[0];
  ASSERT_EQ(ped.edge_types.size(), 2u);
  ASSERT_EQ(ped.edge_types[0].name, "PEDESTRIAN->PEDESTRIAN");
  ASSERT_EQ(ped.edge_types[1].name, "PEDESTRIAN->CYCLIST");
  const std::map<std::pair<int, std::string>, std::vector<int>> expected = {
      {{1, "p0"}, {1}}, {{4, "p0"}, {1, 0}}, {{7, "p0"}, {0}}, {{9, "p0"}, {0, 1}}, {{10, "p2"}, {0, 1}}};
  size_t seen_expected = 0;
  double model_order_gap = 0;  // |reference in model order - x| at t = 4, where the Counter has [1, 0]
  for (int t = 0; t < 12; ++t) {
    std::vector<Scripted> script = scripted_frame(t);
    std::vector<std::vector<double>> states;
    std::vector<FrameAgent> frame;
    for (const Scripted& a : script) states.push_back({a.x, a.y, 0.25, 0, 0, 0});
    for (size_t k = 0; k < script.size(); ++k)
      frame.push_back(FrameAgent{script[k].id, script[k].type, states[k].data(), 6});
    s.step(t, frame);
    if (HasFatalFailure()) return;
    for (size_t b = 0; b < s.out.num_agents(); ++b) {
      const size_t i = s.out.agent(b).scene_index;
      const std::string id(s.online->agent_id(i));
      auto it = expected.find({t, id});
      if (it == expected.end()) continue;
      ++seen_expected;
      EXPECT_EQ(s.counter.order(id), it->second) << "t=" << t << " " << id;
      if (t != 4) continue;
      const std::vector<float> model_order = s.ref->run({s.online->edge_encoding(i, 0), s.online->edge_encoding(i, 1)});
      for (size_t j = 0; j < model_order.size(); ++j)
        model_order_gap = std::max(model_order_gap, double(std::fabs(model_order[j] - s.out.condition(b)[j])));
    }
  }
  const StreamCheck& check = s.check;
  std::printf(
      "two edge types: %zu agent-steps (%zu with both types), max error %.3e; the model order would be "
      "off by %.3e\n",
      check.compared, check.rows_by_count[2], check.max_err, model_order_gap);
  EXPECT_EQ(seen_expected, expected.size());
  EXPECT_GT(check.rows_by_count[2], 5u);
  EXPECT_LE(check.max_err, 1e-6);
  EXPECT_GT(model_order_gap, 1e-4);  // the order matters for this model: the check above can fail
}

}  // namespace
}  // namespace trajrt
