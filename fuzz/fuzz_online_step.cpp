// libFuzzer target: OnlinePredictor::step() (and predict()) on arbitrary frame streams.
//
// Input (little endian), decoded front to back until the bytes run out:
//   byte 0      config: bit 0 model (0 eth_vel, 1 int_ee: vehicles with heading,
//               pedestrians), bit 1 encoder (0 window, 1 incremental)
//   per frame:  op byte: op % 8 in 0..4: t = last t + 1 (0 for the first frame);
//                 5: last t + 2 (a skipped step); 6: the same t again; 7: reset(), t = 0;
//                 bit 3: predict() after the step (most likely; at most 4 per input),
//                 bit 4: + all modes and 3 samples
//               n byte: n % 12 agents follow
//   per agent:  id byte ("p" + b % 24), flags byte:
//                 bits 0-1 type (0 the model's first type, 1 PEDESTRIAN, 2 VEHICLE, 3 unknown)
//                 bit 2 full state row, else positions only; bit 3 is_robot;
//                 bit 4 a raw double (8 bytes: NaN, inf, 1e300, ...) replaces x;
//                 bit 5 wrong state_dim (full rows); bit 6 x += 1e6 (extreme coordinates)
//               int16 x, int16 y (centimetres), int16 heading (milliradians);
//               full rows: state_dim int16 more (hundredths), positions replaced by x, y.
// Checked besides crashes and sanitizer reports: a refused frame changes nothing
// (last_t and num_tracked as before, the documented contract); an accepted one sets
// last_t = t.
// Seeds: fuzz/make_seeds.py encodes the first steps of the ETH test scene and a
// synthetic vehicle scene in this format.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "fuzz_common.h"
#include "trajrt/online_predictor.h"

namespace {

struct Reader {
  const uint8_t* p;
  size_t n;
  bool empty() const { return n == 0; }
  uint8_t u8() {
    if (!n) return 0;
    --n;
    return *p++;
  }
  int16_t i16() {
    const uint16_t lo = u8(), hi = u8();
    return static_cast<int16_t>(lo | (hi << 8));
  }
  double f64() {
    uint8_t b[8] = {};
    for (uint8_t& x : b) x = u8();
    double v;
    std::memcpy(&v, b, 8);
    return v;
  }
};

struct Online {
  std::unique_ptr<trajrt::OnlinePredictor> predictor;
  trajrt::Prediction out;
};

struct State {
  std::shared_ptr<const trajrt::Model> models[2];
  Online online[2][2];
  State() {
    models[0] = trajrt::fuzz::load_model_or_die("eth_vel");
    models[1] = trajrt::fuzz::load_model_or_die("int_ee");
    for (int m = 0; m < 2; ++m)
      for (int e = 0; e < 2; ++e) {
        trajrt::OnlineOptions o;
        o.encoder = e ? trajrt::OnlineEncoder::incremental : trajrt::OnlineEncoder::window;
        o.max_agents = 16;
        o.max_neighbors = 16;
        o.max_samples = 4;
        auto p = trajrt::OnlinePredictor::create(models[m], o);
        if (!p.ok()) {
          std::fprintf(stderr, "fuzz_online_step: %s\n", p.status().message().c_str());
          std::abort();
        }
        online[m][e].predictor = std::move(p).value();
        online[m][e].out = online[m][e].predictor->make_prediction();
      }
  }
};

State& state() {
  static State s;
  return s;
}

constexpr size_t kMaxAgents = 12;

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  State& s = state();
  Reader in{data, size};
  const uint8_t config = in.u8();
  const int m = config & 1, e = (config >> 1) & 1;
  Online& o = s.online[m][e];
  trajrt::OnlinePredictor& online = *o.predictor;
  const trajrt::Model& model = *s.models[m];
  online.reset();

  std::string ids[kMaxAgents];
  std::vector<double> rows(kMaxAgents * 16);
  trajrt::FrameAgent agents[kMaxAgents];
  int frames = 0, predictions = 0;
  while (!in.empty() && frames++ < 48) {
    const uint8_t op = in.u8();
    const size_t n = in.u8() % kMaxAgents;
    const int last = online.last_t();
    int t = last < 0 ? 0 : last + 1;
    switch (op % 8) {
      case 5:
        t = last + 2;
        break;
      case 6:
        t = last < 0 ? 0 : last;
        break;
      case 7:
        online.reset();
        t = 0;
        break;
      default:
        break;
    }
    for (size_t i = 0; i < n; ++i) {
      const uint8_t id = in.u8(), flags = in.u8();
      ids[i] = "p" + std::to_string(id % 24);
      trajrt::FrameAgent& a = agents[i];
      a = trajrt::FrameAgent{};
      a.id = ids[i];
      switch (flags & 3) {
        case 0:
          a.type = model.environment.node_types[0].name;
          break;
        case 1:
          a.type = "PEDESTRIAN";
          break;
        case 2:
          a.type = "VEHICLE";
          break;
        default:
          a.type = "ALIEN";
          break;
      }
      a.is_robot = flags & 8;
      a.x = in.i16() / 100.0;
      a.y = in.i16() / 100.0;
      a.heading = in.i16() / 1000.0;
      if (flags & 16) a.x = in.f64();
      if (flags & 64) a.x += 1e6;
      if (flags & 4) {
        const trajrt::NodeTypeDef* nt = model.find_node_type(a.type);
        int dim = nt ? static_cast<int>(nt->state.size()) : 6;
        if (flags & 32) dim = dim > 1 ? dim - 1 : dim + 1;
        if (dim > 16) dim = 16;
        double* row = rows.data() + i * 16;
        for (int d = 0; d < dim; ++d) row[d] = in.i16() / 100.0;
        row[0] = a.x;
        if (dim > 1) row[1] = a.y;
        a.state = row;
        a.state_dim = dim;
      }
    }
    const int before_t = online.last_t();
    const size_t before_n = online.num_tracked();
    trajrt::Status st = online.step(t, trajrt::Frame{agents, n});
    if (!st.ok()) {
      if (online.last_t() != before_t || online.num_tracked() != before_n) {
        std::fprintf(stderr, "refused frame changed the state: %s\n", st.message().c_str());
        std::abort();
      }
      continue;
    }
    if (online.last_t() != t) {
      std::fprintf(stderr, "accepted frame at t=%d, last_t=%d\n", t, online.last_t());
      std::abort();
    }
    if ((op & 8) && predictions++ < 4) {
      trajrt::PredictRequest req;
      req.all_modes = op & 16;
      req.num_samples = (op & 16) ? 3 : 0;
      req.seed = op;
      (void)online.predict(req, o.out);
      for (size_t a = 0; a < o.out.num_agents(); ++a) (void)online.agent_id(o.out.agent(a).scene_index);
    }
  }
  return 0;
}
