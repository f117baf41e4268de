#include "validate_roles.h"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "trajrt_generated.h"

namespace trajrt {
namespace {

using R = fb::ValueRole;
using Shape = std::vector<int64_t>;

// A map patch side far above any config's, small enough that C * H * W cannot overflow.
constexpr int kMaxPatchSide = 1 << 12;
// Element counts saturate here: no role value comes near it, and products stay exact below.
constexpr int64_t kNumelCap = int64_t{1} << 40;

std::string text(const Shape& s) {
  std::string out = "[";
  for (size_t i = 0; i < s.size(); ++i) out += (i ? ", " : "") + std::to_string(s[i]);
  return out + "]";
}

Shape shape_of(const fb::Value& v) {
  Shape s;
  for (int d : *v.shape()) s.push_back(d);
  return s;
}

// Element count of a shape with no dynamic (negative) dim, else -1.
int64_t static_numel(const Shape& s) {
  int64_t n = 1;
  for (int64_t d : s) {
    if (d < 0) return -1;
    n = d == 0 ? 0 : (n > kNumelCap / d ? kNumelCap : n * d);
  }
  return n;
}

const fb::NodeType* find_type(const fb::Environment& env, const flatbuffers::String* name) {
  if (!name) return nullptr;
  for (const fb::NodeType* nt : *env.node_types())
    if (nt->name()->str() == name->str()) return nt;
  return nullptr;
}

int64_t state_dims(const fb::NodeType* nt) { return nt ? static_cast<int64_t>(nt->state()->size()) : -1; }

// The sizes the environment, the hyperparameters and the map spec fix for one agent's role values.
struct RoleSizes {
  std::string agent;
  int64_t T = 0;                   // maximum_history_length + 1
  int64_t D = 0;                   // the node type's state dims
  int64_t PH = 0;                  // prediction_horizon
  int64_t robot = -1;              // the robot type's state dims; -1: no robot type
  int64_t X = -1;                  // the encoder's Condition size; -1: not known (yet)
  int64_t latent = 0;              // latent_n * latent_k
  std::vector<int64_t> edge_dims;  // per edge type, the neighbour type's state dims (-1: unknown type)
  std::optional<Shape> map;        // the MapPatch shape the spec implies
};

// What a role value must be: its shape (exact: dim by dim; else only its element count
// counts, for the 1-d roles) and where that comes from. nullopt: the role fixes nothing here.
struct Expected {
  Shape shape;
  bool exact;
  std::string why;
};

std::optional<Expected> expected_for(const RoleSizes& s, const fb::Value& v) {
  const std::string node = std::to_string(s.D) + "-dim " + s.agent + " state";
  const std::string robot = "the " + std::to_string(s.robot) + "-dim robot state";
  switch (v.role()) {
    case R::NodeHistory:
      return Expected{{s.T, s.D}, true, "maximum_history_length + 1 rows of the " + node};
    case R::EdgeNeighbors: {
      if (v.edge_type() < 0 || static_cast<size_t>(v.edge_type()) >= s.edge_dims.size()) return std::nullopt;
      const int64_t dn = s.edge_dims[static_cast<size_t>(v.edge_type())];
      if (dn < 0) return std::nullopt;
      return Expected{
          {s.T, dn}, true, "maximum_history_length + 1 rows of the " + std::to_string(dn) + "-dim neighbour state"};
    }
    case R::EdgeMask:
      return Expected{{1}, false, "one mask value"};
    case R::VelocityHeading:
      return Expected{{1}, false, "one heading"};
    case R::HeadingCorrection:
      return Expected{{1}, false, "one heading correction"};
    case R::NodeCurrentState:
      return Expected{{s.D}, false, "the " + node};
    case R::RobotPresent:
    case R::RobotStep:
      if (s.robot < 0) return std::nullopt;
      return Expected{{s.robot}, false, robot};
    case R::RobotFuture:
      if (s.robot < 0) return std::nullopt;
      return Expected{{s.PH, s.robot}, true, "prediction_horizon rows of " + robot};
    case R::MapPatch:
      if (!s.map) return std::nullopt;
      return Expected{*s.map, true, "[map_channels, patch[1] + patch[3], patch[0] + patch[2]] of the map encoder spec"};
    case R::Condition:
      if (s.X < 0) return std::nullopt;
      return Expected{{s.X}, false, "the encoder's Condition"};
    case R::LatentSample:
      return Expected{{s.latent}, false, "latent_n * latent_k"};
    default:
      return std::nullopt;
  }
}

bool matches(const Shape& actual, const Expected& e) {
  if (e.exact) return actual == e.shape;
  return static_numel(actual) == static_numel(e.shape);
}

Status check_graph(const RoleSizes& s, const fb::Graph& g, const std::string& label) {
  for (const fb::Value* v : *g.values()) {
    // No value of a Trajectron++ graph is empty, and ops that split a value into blocks
    // divide by its dims (fuzz_model_mutate: a Concat output [0, 12] divided by zero).
    for (int d : *v->shape())
      if (d == 0)
        return Status::CorruptModel(label + ": value '" + v->name()->str() + "' has shape " + text(shape_of(*v)) +
                                    " with a zero dim; every value needs at least one element");
    const std::optional<Expected> e = expected_for(s, *v);
    if (!e) continue;
    const Shape actual = shape_of(*v);
    if (matches(actual, *e)) continue;
    return Status::CorruptModel(label + ": " + fb::EnumNameValueRole(v->role()) + " value '" + v->name()->str() +
                                "' has shape " + text(actual) + "; " + e->why + " is " + text(e->shape));
  }
  return Status::Ok();
}

// The encoder's Condition output fixes X for the other graphs.
Status condition_size(const fb::Graph& encoder, const std::string& label, int64_t& X) {
  for (const fb::Value* v : *encoder.values()) {
    if (v->role() != R::Condition) continue;
    X = static_numel(shape_of(*v));
    if (X <= 0)
      return Status::CorruptModel(label + ": Condition value '" + v->name()->str() + "' has shape " +
                                  text(shape_of(*v)) + "; it needs a fixed, non-zero size");
    return Status::Ok();
  }
  return Status::Ok();  // no Condition: validate_model's graph checks say so
}

Status map_patch_shape(const fb::MapEncoderSpec& m, const std::string& label, int64_t D, std::optional<Shape>& out) {
  if (m.patch_size()->size() != 4) return Status::Ok();  // validate_model's map encoder checks say so
  const auto* p = m.patch_size();
  for (int side : *p)
    if (side < 0 || side > kMaxPatchSide)
      return Status::CorruptModel(label + ": map encoder patch_size entry " + std::to_string(side) + " is outside 0.." +
                                  std::to_string(kMaxPatchSide));
  const Shape shape{m.map_channels(), int64_t{p->Get(1)} + p->Get(3), int64_t{p->Get(0)} + p->Get(2)};
  if (shape[1] == 0 || shape[2] == 0)
    return Status::CorruptModel(label + ": map encoder patch_size gives an empty patch " + text(shape));
  if (m.heading_state_index() < 0 || m.heading_state_index() >= D)
    return Status::CorruptModel(label + ": map encoder heading_state_index " + std::to_string(m.heading_state_index()) +
                                " is outside the " + std::to_string(D) + "-dim state");
  out = shape;
  return Status::Ok();
}

// Every node type's state starts with the position (x, y) the front end reads.
Status check_state_layouts(const fb::Environment& env) {
  for (const fb::NodeType* nt : *env.node_types()) {
    if (nt->state()->size() < 2)
      return Status::CorruptModel("node type '" + nt->name()->str() + "' state layout has " +
                                  std::to_string(nt->state()->size()) + " dims; the position needs 2 (x, y first)");
  }
  return Status::Ok();
}

Status agent_sizes(const fb::Model& model, const fb::AgentGraph& agent, const fb::NodeType& nt, RoleSizes& s) {
  const fb::Environment& env = *model.environment();
  const fb::Hyperparameters& hp = *model.hyperparameters();
  s.agent = agent.node_type()->str();
  const std::string label = "agent '" + s.agent + "'";
  s.T = int64_t{hp.maximum_history_length()} + 1;
  s.D = state_dims(&nt);
  s.PH = hp.prediction_horizon();
  s.latent = int64_t{hp.latent_n()} * hp.latent_k();
  if (env.robot_type() && env.robot_type()->size() > 0) s.robot = state_dims(find_type(env, env.robot_type()));
  if (agent.dynamics()->kind() == fb::DynamicsKind::Unicycle && s.D < 4)
    return Status::CorruptModel(label + " has Unicycle dynamics and a " + std::to_string(s.D) +
                                "-dim state; the initial heading needs velocity dims 2 and 3");
  for (const fb::EdgeType* e : *agent.edge_types()) {
    const int64_t dn = state_dims(find_type(env, e->dst()));
    if (dn >= 0 && e->neighbor_state_dim() != dn)
      return Status::CorruptModel(label + " edge type '" + e->name()->str() + "' has neighbor_state_dim " +
                                  std::to_string(e->neighbor_state_dim()) + "; node type '" + e->dst()->str() +
                                  "' has " + std::to_string(dn) + " state dims");
    s.edge_dims.push_back(dn);
  }
  if (agent.map_encoder()) TRAJRT_RETURN_IF_ERROR(map_patch_shape(*agent.map_encoder(), label, s.D, s.map));
  return condition_size(*agent.encoder(), label + " encoder", s.X);
}

Status check_agent(const fb::Model& model, const fb::AgentGraph& agent) {
  const fb::NodeType* nt = find_type(*model.environment(), agent.node_type());
  if (!nt) return Status::Ok();  // validate_model's agent checks say so
  RoleSizes s;
  TRAJRT_RETURN_IF_ERROR(agent_sizes(model, agent, *nt, s));
  const std::string label = "agent '" + s.agent + "' ";
  TRAJRT_RETURN_IF_ERROR(check_graph(s, *agent.encoder(), label + "encoder"));
  TRAJRT_RETURN_IF_ERROR(check_graph(s, *agent.decoder_initial(), label + "decoder_initial"));
  TRAJRT_RETURN_IF_ERROR(check_graph(s, *agent.decoder_step(), label + "decoder_step"));
  if (const fb::Graph* init = agent.dynamics()->initializer())
    TRAJRT_RETURN_IF_ERROR(check_graph(s, *init, label + "dynamics initializer"));
  return Status::Ok();
}

}  // namespace

Status validate_roles(const fb::Model& model) {
  TRAJRT_RETURN_IF_ERROR(check_state_layouts(*model.environment()));
  for (const fb::AgentGraph* agent : *model.agents()) TRAJRT_RETURN_IF_ERROR(check_agent(model, *agent));
  return Status::Ok();
}

}  // namespace trajrt
