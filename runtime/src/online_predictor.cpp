// OnlinePredictor (trajrt/online_predictor.h): the per-agent state buffers and frame
// handling shared by both encoder modes, window mode on the offline Predictor, and
// the incremental mode's encoder (online_encoder.h) plus the shared decoder rollout.
#include "trajrt/online_predictor.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include "exception_status.h"
#include "online_encoder.h"
#include "prediction_access.h"
#include "shared_options.h"
#include "trajrt/scene_inputs.h"

namespace trajrt {

using detail::PredictionAccess;

const char* online_encoder_name(OnlineEncoder e) { return e == OnlineEncoder::window ? "window" : "incremental"; }

bool parse_online_encoder(std::string_view name, OnlineEncoder& out) {
  if (name == "window")
    out = OnlineEncoder::window;
  else if (name == "incremental")
    out = OnlineEncoder::incremental;
  else
    return false;
  return true;
}

namespace {

uint64_t hash_id(std::string_view s) {
  uint64_t h = 1469598103934665603ull;  // FNV-1a
  for (char c : s) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ull;
  return h;
}

// Where a type's derived quantities live in its state row (-1: absent).
struct DerivedDims {
  int vx = -1, vy = -1, ax = -1, ay = -1, heading = -1, heading_rate = -1;
  bool derivable = true;  // every dim is one of position, velocity, acceleration, heading
};

DerivedDims derived_dims(const NodeTypeDef& t) {
  DerivedDims d;
  for (size_t i = 0; i < t.state.size(); ++i) {
    const StateDim& s = t.state[i];
    const int k = static_cast<int>(i);
    if (s.quantity == "position" && (s.axis == "x" || s.axis == "y") && k < 2) continue;
    if (s.quantity == "velocity" && s.axis == "x")
      d.vx = k;
    else if (s.quantity == "velocity" && s.axis == "y")
      d.vy = k;
    else if (s.quantity == "acceleration" && s.axis == "x")
      d.ax = k;
    else if (s.quantity == "acceleration" && s.axis == "y")
      d.ay = k;
    else if (s.quantity == "heading" && s.axis == "°")
      d.heading = k;
    else if (s.quantity == "heading" && s.axis == "d°")
      d.heading_rate = k;
    else
      d.derivable = false;
  }
  if (t.state.size() < 2 || t.state[0].quantity != "position" || t.state[1].quantity != "position") d.derivable = false;
  return d;
}

double wrap_angle(double a) {
  const double pi = 3.14159265358979323846;
  while (a > pi) a -= 2 * pi;
  while (a < -pi) a += 2 * pi;
  return a;
}

}  // namespace

struct OnlinePredictor::Impl {
  struct Slot {
    bool used = false;
    size_t id_len = 0;
    uint64_t hash = 0;
    int env_type = -1, agent = -1, dim = 0;
    bool is_robot = false;
    int last_seen = -1;  // last t the agent was in a frame
    int begin_t = 0;     // timestep of buffer row `begin`
    int begin = 0, rows = 0;
    uint64_t seq = 0;  // appearance order
  };

  Status status;
  const Model* model = nullptr;
  OnlineOptions options;
  double dt = 0;
  int window_rows = 0;  // rows a track view must hold
  int cap_rows = 0;     // buffer rows per slot (2 x window: amortised shifting)
  int keep_steps = 0;   // steps an absent agent is kept: len(removal filter) - 1
  size_t max_dim = 0;
  std::vector<DerivedDims> dims;   // per environment type
  std::vector<int> agent_of_type;  // environment type -> model agent or -1

  std::vector<Slot> slots;    // [max_agents]
  std::vector<char> ids;      // [max_agents][max_id_length]
  std::vector<double> rows;   // [max_agents][cap_rows][max_dim]
  std::vector<size_t> order;  // used slots in appearance order
  size_t num_order = 0;
  uint64_t next_seq = 0;
  int last_t = -1;

  // Per-step scratch (validated frame).
  std::vector<int> match;           // frame agent -> slot or -1
  std::vector<unsigned char> seen;  // slot present in this frame
  std::vector<size_t> order_scratch;

  // The scene view over the buffers.
  std::vector<AgentTrack> view;
  std::vector<size_t> view_slot;
  std::vector<int> type_of;
  const SceneMap* map = nullptr;

  // window mode
  std::unique_ptr<Predictor> predictor;
  // incremental mode
  std::unique_ptr<detail::OnlineEncoder> encoder;
  std::vector<detail::OnlineNode> nodes;  // per view index

  const char* id_of(size_t s) const { return &ids[s * options.max_id_length]; }
  // Row r of slot s's buffer: rows are state_dim apart (a track view is contiguous).
  double* row(size_t s, int r) {
    return &rows[s * static_cast<size_t>(cap_rows) * std::max<size_t>(max_dim, 1) +
                 static_cast<size_t>(r) * static_cast<size_t>(slots[s].dim)];
  }
  Scene scene() const { return Scene{dt, view.data(), num_order, map}; }

  int find_slot(std::string_view id, uint64_t h) const {
    for (size_t k = 0; k < num_order; ++k) {
      const Slot& s = slots[order[k]];
      if (s.hash == h && s.id_len == id.size() && std::memcmp(id_of(order[k]), id.data(), id.size()) == 0)
        return static_cast<int>(order[k]);
    }
    return -1;
  }

  Status validate(int t, const Frame& frame);
  void append_row(size_t s, int t, const FrameAgent* a);
  void rebuild_view();
};

OnlinePredictor::OnlinePredictor(std::shared_ptr<const Model> model, const OnlineOptions& options)
    : model_(std::move(model)), options_(options), impl_(std::make_unique<Impl>()) {
  Impl& im = *impl_;
  im.options = options;
  auto fail = [&](Status s) { im.status = std::move(s); };
  if (!model_) {
    fail(Status::InvalidArgument("no model"));
    return;
  }
  im.model = model_.get();
  if (options.max_agents == 0) {
    fail(Status::InvalidArgument("max_agents must be at least 1"));
    return;
  }
  if (options.max_id_length == 0) {
    fail(Status::InvalidArgument("max_id_length must be at least 1"));
    return;
  }
  const Hyperparameters& h = model_->hyperparameters;
  const int la = static_cast<int>(h.edge_addition_filter.size()), lr = static_cast<int>(h.edge_removal_filter.size());
  im.window_rows = std::max(h.maximum_history_length, std::max(la - 1, 0) + std::max(lr - 1, 0)) + 1;
  im.cap_rows = 2 * im.window_rows;
  im.keep_steps = std::max(lr - 1, 0);
  im.dt = static_cast<double>(model_->environment.dt);
  for (const NodeTypeDef& t : model_->environment.node_types) {
    im.max_dim = std::max(im.max_dim, t.state.size());
    im.dims.push_back(derived_dims(t));
    int agent = -1;
    for (size_t a = 0; a < model_->graph().agents.size(); ++a)
      if (model_->graph().agents[a].node_type == t.name) agent = static_cast<int>(a);
    im.agent_of_type.push_back(agent);
  }
  const size_t n = options.max_agents;
  im.slots.assign(n, Impl::Slot{});
  im.ids.assign(n * options.max_id_length, 0);
  im.rows.assign(n * static_cast<size_t>(im.cap_rows) * std::max<size_t>(im.max_dim, 1), 0.0);
  im.order.assign(n, 0);
  im.order_scratch.assign(n, 0);
  im.match.assign(n, -1);
  im.seen.assign(n, 0);
  im.view.assign(n, AgentTrack{});
  im.view_slot.assign(n, 0);
  im.type_of.assign(n, -1);
  im.nodes.assign(n, detail::OnlineNode{});

  if (options.encoder == OnlineEncoder::window) {
    PredictorOptions po;
    detail::copy_shared_options(options, po);
    po.spin_us = options.spin_us;
    po.precision = options.precision;  // not in the C mirrors: not a shared option
    auto p = Predictor::create(model_, po);
    if (!p.ok()) {
      fail(p.status());
      return;
    }
    im.predictor = std::move(*p);
  } else {
    auto e = detail::OnlineEncoder::create(*model_, options);
    if (!e.ok()) {
      fail(e.status());
      return;
    }
    im.encoder = std::move(*e);
  }
}

OnlinePredictor::~OnlinePredictor() = default;

Result<std::unique_ptr<OnlinePredictor>> OnlinePredictor::create(std::shared_ptr<const Model> model,
                                                                 const OnlineOptions& options) try {
  auto p = std::make_unique<OnlinePredictor>(std::move(model), options);
  if (!p->status().ok()) return p->status();
  return p;
} catch (...) {  // an allocation or a decoder thread that fails is a Status (exception_status.h)
  return detail::current_exception_status("OnlinePredictor::create");
}

const Status& OnlinePredictor::status() const { return impl_->status; }

Status OnlinePredictor::Impl::validate(int t, const Frame& frame) {
  if (t < 0) return Status::InvalidArgument("step t = " + std::to_string(t) + " is negative");
  if (last_t >= 0 && t != last_t + 1)
    return Status::InvalidArgument("step t = " + std::to_string(t) + " does not follow the last step " +
                                   std::to_string(last_t) +
                                   " (steps must be consecutive; reset() starts a new stream)");
  if (frame.num_agents > 0 && !frame.agents) return Status::InvalidArgument("frame has agents but no agent array");
  if (frame.num_agents > options.max_agents)
    return Status::CapacityExceeded(
        "frame has " + std::to_string(frame.num_agents) +
        " agents; the online predictor was built for max_agents = " + std::to_string(options.max_agents));
  const auto& types = model->environment.node_types;
  int robots = 0;
  std::fill(seen.begin(), seen.end(), 0);
  size_t fresh = 0;
  for (size_t i = 0; i < frame.num_agents; ++i) {
    const FrameAgent& a = frame.agents[i];
    auto name = [&]() { return "agent '" + std::string(a.id) + "'"; };
    if (a.id.empty()) return Status::InvalidArgument("frame agent " + std::to_string(i) + " has an empty id");
    if (a.id.size() > options.max_id_length)
      return Status::CapacityExceeded(name() +
                                      ": id longer than max_id_length = " + std::to_string(options.max_id_length));
    int type = -1;
    for (size_t k = 0; k < types.size(); ++k)
      if (types[k].name == a.type) type = static_cast<int>(k);
    if (type < 0)
      return Status::InvalidArgument(name() + " has type '" + std::string(a.type) +
                                     "', which the model's environment does not know");
    const size_t dim = types[static_cast<size_t>(type)].state.size();
    if (a.state) {
      if (a.state_dim != static_cast<int>(dim))
        return Status::InvalidArgument(name() + " of type " + std::string(a.type) + " has " +
                                       std::to_string(a.state_dim) + " state dims; the model expects " +
                                       std::to_string(dim));
      for (size_t d = 0; d < dim; ++d)
        if (!std::isfinite(a.state[d]))
          return Status::InvalidArgument(name() + " has a non-finite state at t = " + std::to_string(t));
    } else {
      const DerivedDims& dd = dims[static_cast<size_t>(type)];
      if (!dd.derivable)
        return Status::InvalidArgument(name() + ": the state of type " + std::string(a.type) +
                                       " cannot be derived from positions; give full states");
      if (!std::isfinite(a.x) || !std::isfinite(a.y) || (dd.heading >= 0 && !std::isfinite(a.heading)))
        return Status::InvalidArgument(name() + " has a non-finite position or heading at t = " + std::to_string(t));
    }
    if (a.is_robot && ++robots > 1) return Status::InvalidArgument("frame has more than one robot agent");
    const uint64_t h = hash_id(a.id);
    for (size_t j = 0; j < i; ++j)
      if (frame.agents[j].id == a.id) return Status::InvalidArgument(name() + " appears twice in the frame");
    const int s = find_slot(a.id, h);
    match[i] = s;
    if (s >= 0) {
      if (slots[static_cast<size_t>(s)].env_type != type)
        return Status::InvalidArgument(name() + " changed its type to " + std::string(a.type));
      seen[static_cast<size_t>(s)] = 1;
    } else {
      ++fresh;
    }
  }
  size_t kept = 0;
  for (size_t k = 0; k < num_order; ++k) {
    const size_t s = order[k];
    if (seen[s] || t - slots[s].last_seen <= keep_steps) ++kept;
  }
  if (kept + fresh > options.max_agents)
    return Status::CapacityExceeded(
        "tracking " + std::to_string(kept + fresh) +
        " agents (incl. those kept after leaving) exceeds max_agents = " + std::to_string(options.max_agents));
  if (encoder) TRAJRT_RETURN_IF_ERROR(encoder->check_frame(frame, map));
  return Status::Ok();
}

void OnlinePredictor::Impl::append_row(size_t s, int t, const FrameAgent* a) {
  Slot& sl = slots[s];
  const size_t dim = static_cast<size_t>(sl.dim);
  if (sl.rows > 0 && sl.begin_t + sl.rows != t) sl.rows = 0;  // a gap: a new track
  if (sl.rows == 0) sl.begin = 0, sl.begin_t = t;
  if (sl.begin + sl.rows == cap_rows) {  // keep the newest window_rows - 1 rows
    const int keep = window_rows - 1;
    const int from = sl.begin + sl.rows - keep;
    std::memmove(row(s, 0), row(s, from), static_cast<size_t>(keep) * dim * sizeof(double));
    sl.begin_t += from;
    sl.begin = 0;
    sl.rows = keep;
  }
  double* r = row(s, sl.begin + sl.rows);
  double* prev = sl.rows > 0 ? row(s, sl.begin + sl.rows - 1) : nullptr;
  ++sl.rows;
  if (!a) {  // kept after leaving (incremental mode): a NaN row, as the original's buffer
    std::fill(r, r + dim, std::numeric_limits<double>::quiet_NaN());
    return;
  }
  if (a->state) {
    std::memcpy(r, a->state, dim * sizeof(double));
    return;
  }
  // Positions only: causal derivatives, as derivative_of(causal) on the whole track.
  const DerivedDims& dd = dims[static_cast<size_t>(sl.env_type)];
  std::fill(r, r + dim, 0.0);
  r[0] = a->x;
  r[1] = a->y;
  if (dd.heading >= 0) r[dd.heading] = a->heading;
  if (prev && std::isnan(prev[0])) prev = nullptr;  // after a NaN row: start again
  if (!prev) return;                                // first step: velocity not known yet
  const int steps = sl.rows;                        // incl. this row
  auto diff = [&](int d, int from_dim, bool angle) {
    if (d < 0) return;
    const double delta = angle ? wrap_angle(r[from_dim] - prev[from_dim]) : r[from_dim] - prev[from_dim];
    r[d] = delta / dt;
    if (steps == 2) prev[d] = r[d];  // [x1 - x0, x1 - x0, ...]
  };
  diff(dd.vx, 0, false);
  diff(dd.vy, 1, false);
  if (dd.heading >= 0) diff(dd.heading_rate, dd.heading, true);
  // Accelerations from the (possibly just rewritten) velocities: a0 = a1 = 0.
  if (dd.ax >= 0 && dd.vx >= 0) r[dd.ax] = steps == 2 ? 0.0 : (r[dd.vx] - prev[dd.vx]) / dt;
  if (dd.ay >= 0 && dd.vy >= 0) r[dd.ay] = steps == 2 ? 0.0 : (r[dd.vy] - prev[dd.vy]) / dt;
  if (steps == 2) {
    if (dd.ax >= 0) prev[dd.ax] = 0.0;
    if (dd.ay >= 0) prev[dd.ay] = 0.0;
  }
}

void OnlinePredictor::Impl::rebuild_view() {
  const auto& types = model->environment.node_types;
  for (size_t k = 0; k < num_order; ++k) {
    const size_t s = order[k];
    const Slot& sl = slots[s];
    AgentTrack& a = view[k];
    a.id = std::string_view(id_of(s), sl.id_len);
    a.type = types[static_cast<size_t>(sl.env_type)].name;
    a.first_timestep = sl.begin_t + sl.begin;
    a.num_steps = sl.rows;
    a.states = row(s, sl.begin);
    a.state_dim = sl.dim;
    a.is_robot = sl.is_robot;
    view_slot[k] = s;
    type_of[k] = sl.env_type;
  }
}

Status OnlinePredictor::step(int t, const Frame& frame) {
  Impl& im = *impl_;
  if (!im.status.ok()) return im.status;
  TRAJRT_RETURN_IF_ERROR(im.validate(t, frame));  // nothing changes before this passes
  const bool incremental = im.encoder != nullptr;
  // Drop the agents gone for longer than the removal filter looks back.
  size_t kept = 0;
  for (size_t k = 0; k < im.num_order; ++k) {
    const size_t s = im.order[k];
    if (im.seen[s] || t - im.slots[s].last_seen <= im.keep_steps)
      im.order[kept++] = s;
    else
      im.slots[s].used = false;
  }
  im.num_order = kept;
  // Present agents: append their row (new agents get a free slot, in frame order).
  for (size_t i = 0; i < frame.num_agents; ++i) {
    const FrameAgent& a = frame.agents[i];
    size_t s;
    if (im.match[i] >= 0) {
      s = static_cast<size_t>(im.match[i]);
    } else {
      s = 0;
      while (im.slots[s].used) ++s;  // validate() made sure one is free
      Impl::Slot& sl = im.slots[s];
      sl = Impl::Slot{};
      sl.used = true;
      sl.id_len = a.id.size();
      sl.hash = hash_id(a.id);
      std::memcpy(&im.ids[s * im.options.max_id_length], a.id.data(), a.id.size());
      for (size_t k = 0; k < im.model->environment.node_types.size(); ++k)
        if (im.model->environment.node_types[k].name == a.type) sl.env_type = static_cast<int>(k);
      sl.agent = im.agent_of_type[static_cast<size_t>(sl.env_type)];
      sl.dim = static_cast<int>(im.model->environment.node_types[static_cast<size_t>(sl.env_type)].state.size());
      sl.seq = im.next_seq++;
      im.order[im.num_order++] = s;
      im.seen[s] = 2;  // new
    }
    im.slots[s].is_robot = a.is_robot;
    im.append_row(s, t, &a);
    im.slots[s].last_seen = t;
  }
  if (incremental)  // kept after leaving: a NaN row
    for (size_t k = 0; k < im.num_order; ++k)
      if (!im.seen[im.order[k]]) im.append_row(im.order[k], t, nullptr);
  im.rebuild_view();
  im.last_t = t;
  if (incremental) {
    detail::OnlineNode* nodes = im.nodes.data();
    for (size_t k = 0; k < im.num_order; ++k) {
      const size_t s = im.order[k];
      const Impl::Slot& sl = im.slots[s];
      nodes[k] = {s, sl.agent, sl.last_seen == t, sl.is_robot, im.seen[s] == 2};
    }
    im.encoder->encode(im.scene(), im.type_of.data(), nodes, t);
  }
  return Status::Ok();
}

Status OnlinePredictor::predict(const PredictRequest& request, Prediction& out) {
  Impl& im = *impl_;
  if (!im.status.ok()) return im.status;
  if (im.encoder) return im.encoder->predict(request, out);
  if (im.last_t < 0) return Status::InvalidArgument("predict() before the first step()");
  return im.predictor->predict(im.scene(), im.last_t, request, out);
}

Prediction OnlinePredictor::make_prediction() const {
  const Impl& im = *impl_;
  if (im.encoder) return im.encoder->make_prediction();
  if (im.predictor) return im.predictor->make_prediction();
  return Prediction();
}

void OnlinePredictor::set_map(const SceneMap* map) { impl_->map = map; }

void OnlinePredictor::reset() {
  Impl& im = *impl_;
  for (Impl::Slot& s : im.slots) s.used = false;
  im.num_order = 0;
  im.last_t = -1;
}

std::string_view OnlinePredictor::agent_id(size_t scene_index) const {
  return scene_index < impl_->num_order ? impl_->view[scene_index].id : std::string_view();
}
Precision OnlinePredictor::precision() const {
  if (impl_->predictor) return impl_->predictor->precision();
  return impl_->encoder ? impl_->encoder->core().precision : impl_->options.precision;
}
const std::string& OnlinePredictor::precision_note() const {
  static const std::string kNone;
  if (impl_->predictor) return impl_->predictor->precision_note();
  return impl_->encoder ? impl_->encoder->core().precision_note : kNone;
}
size_t OnlinePredictor::num_tracked() const { return impl_->num_order; }
int OnlinePredictor::last_t() const { return impl_->last_t; }
Scene OnlinePredictor::scene_view() const { return impl_->scene(); }

int OnlinePredictor::history_lstm_steps(size_t scene_index) const {
  const Impl& im = *impl_;
  if (!im.encoder || scene_index >= im.num_order) return -1;
  const size_t s = im.view_slot[scene_index];
  return im.slots[s].agent < 0 || im.slots[s].is_robot ? -1 : im.encoder->history_steps(s);
}

int OnlinePredictor::edge_lstm_steps(size_t scene_index, size_t edge_type) const {
  const Impl& im = *impl_;
  if (!im.encoder || scene_index >= im.num_order) return -1;
  const size_t s = im.view_slot[scene_index];
  if (im.slots[s].agent < 0 || im.slots[s].is_robot ||
      edge_type >= im.model->graph().agents[static_cast<size_t>(im.slots[s].agent)].edge_types.size())
    return -1;
  return im.encoder->edge_steps(s, edge_type);
}

const float* OnlinePredictor::edge_encoding(size_t scene_index, size_t edge_type) const {
  const Impl& im = *impl_;
  if (!im.encoder || scene_index >= im.num_order) return nullptr;
  const Impl::Slot& slot = im.slots[im.view_slot[scene_index]];
  if (slot.agent < 0 || slot.is_robot) return nullptr;
  return im.encoder->edge_encoding(static_cast<size_t>(slot.agent), scene_index, edge_type);
}

}  // namespace trajrt
