// The JSON scene reader (docs/scene_format.md): exact round trip, the ETH test
// scene in JSON predicts as the raw file does, and every malformed input is an
// error Status naming the problem.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "eth_ucy_reader.h"
#include "json_scene_reader.h"
#include "trajrt/predictor.h"

namespace trajrt::data {
namespace {

std::string temp_dir() {
  static std::string dir = [] {
    char tmpl[] = "/tmp/json_scene_reader_test.XXXXXX";
    const char* d = mkdtemp(tmpl);
    return std::string(d ? d : "/tmp");
  }();
  return dir;
}

void write_file(const std::string& path, const std::string& bytes) { std::ofstream(path, std::ios::binary) << bytes; }

TEST(JsonSceneReader, RoundTripIsExact) {
  OwnedScene s;
  s.dt = 0.5;
  OwnedAgent a{"ped \"1\"", "PEDESTRIAN", 3, 6, false, {}};
  for (int k = 0; k < 4; ++k)
    for (int d = 0; d < 6; ++d) a.states.push_back(0.1 * k + 1.0 / 3.0 * d - 1e-300 * k + (d == 5 ? 1e10 : 0));
  OwnedAgent r{"ego", "VEHICLE", 0, 8, true, std::vector<double>(8 * 8, -2.5)};
  s.agents = {a, r};
  s.has_map = true;
  s.map.channels = 2;
  s.map.size_x = 3;
  s.map.size_y = 4;
  const double h[3][3] = {{2, 0, 10}, {0, 2, 20.25}, {0, 0, 1}};
  std::memcpy(s.map.homography, h, sizeof h);
  for (int i = 0; i < 24; ++i) s.map_data.push_back(static_cast<uint8_t>(i * 10));
  s.rebuild_tracks();

  const std::string dir = temp_dir();
  write_file(dir + "/map.bin", std::string(s.map_data.begin(), s.map_data.end()));
  write_file(dir + "/scene.json", scene_to_json(s, "map.bin"));
  auto back = read_json_scene(dir + "/scene.json");
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->name, "scene");
  EXPECT_EQ(back->dt, s.dt);
  EXPECT_EQ(back->timesteps, 8);
  ASSERT_EQ(back->agents.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(back->agents[i].id, s.agents[i].id);
    EXPECT_EQ(back->agents[i].type, s.agents[i].type);
    EXPECT_EQ(back->agents[i].first_timestep, s.agents[i].first_timestep);
    EXPECT_EQ(back->agents[i].state_dim, s.agents[i].state_dim);
    EXPECT_EQ(back->agents[i].is_robot, s.agents[i].is_robot);
    EXPECT_EQ(back->agents[i].states, s.agents[i].states);  // bit-exact doubles
  }
  ASSERT_TRUE(back->has_map);
  EXPECT_EQ(back->map_data, s.map_data);
  const Scene view = back->scene();
  ASSERT_NE(view.map, nullptr);
  EXPECT_EQ(view.map->data, back->map_data.data());
  EXPECT_EQ(view.map->channels, 2);
  EXPECT_EQ(view.map->size_x, 3);
  EXPECT_EQ(view.map->size_y, 4);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_EQ(view.map->homography[i][j], h[i][j]);
  EXPECT_EQ(view.num_agents, 2u);
  EXPECT_EQ(view.agents[1].num_steps, 8);
  EXPECT_TRUE(view.agents[1].is_robot);

  // The views survive a move (the map bytes are not copied).
  OwnedScene moved = std::move(back).value();
  EXPECT_EQ(moved.scene().map->data, moved.map_data.data());
  EXPECT_EQ(moved.scene().agents[0].states, moved.agents[0].states.data());
}

TEST(JsonSceneReader, SceneWithoutMapHasNoMap) {
  auto s = parse_json_scene(R"({"dt": 0.4, "agents": []})", ".");
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_FALSE(s->has_map);
  EXPECT_EQ(s->scene().map, nullptr);
  EXPECT_EQ(s->scene().num_agents, 0u);
}

// The ETH test scene around t = 137 as JSON (tests/data/eth_t137_scene.json, cut
// from the raw file with rebased timesteps) predicts what the raw file does.
TEST(JsonSceneReader, EthSceneMatchesTheRawFile) {
  auto json_scene = read_json_scene(std::string(TRAJRT_TEST_DATA_DIR) + "/eth_t137_scene.json");
  ASSERT_TRUE(json_scene.ok()) << json_scene.status();
  EXPECT_EQ(json_scene->agents.size(), 10u);
  auto raw =
      read_eth_ucy(std::string(TRAJRT_SHARED_DIR) + "/trajectron/raw/eth/test/biwi_eth.txt", Derivative::central);
  ASSERT_TRUE(raw.ok()) << raw.status();
  auto model = Model::load(std::string(TRAJRT_TEST_MODELS_DIR) + "/eth_vel.trajrt");
  ASSERT_TRUE(model.ok()) << model.status();
  PredictorOptions options;
  options.max_agents = 512;
  options.max_neighbors = 512;
  options.max_samples = 0;
  auto predictor = Predictor::create(*model, options);
  ASSERT_TRUE(predictor.ok()) << predictor.status();
  Prediction from_json = (*predictor)->make_prediction(), from_raw = (*predictor)->make_prediction();
  PredictRequest request;
  ASSERT_TRUE((*predictor)->predict(json_scene->scene(), 7, request, from_json).ok());
  ASSERT_TRUE((*predictor)->predict(raw->scene(), 137, request, from_raw).ok());
  ASSERT_GT(from_json.num_agents(), 0u);
  ASSERT_EQ(from_json.num_agents(), from_raw.num_agents());
  double max_err = 0;
  for (size_t a = 0; a < from_json.num_agents(); ++a) {
    EXPECT_EQ(json_scene->agents[from_json.agent(a).scene_index].id, raw->agents[from_raw.agent(a).scene_index].id);
    for (int k = 0; k < 2 * from_json.horizon(); ++k)
      max_err = std::max(max_err, double(std::fabs(from_json.most_likely(a)[k] - from_raw.most_likely(a)[k])));
  }
  EXPECT_LT(max_err, 1e-5);
}

struct Malformed {
  const char* name;
  std::string text;
  const char* message;  // expected in the Status message
  StatusCode code = StatusCode::invalid_argument;
};

std::string agent_json(const std::string& fields) { return R"({"dt": 0.4, "agents": [)" + fields + "]}"; }
const std::string kRows = R"([[0, 0, 1, 0, 0, 0], [0.4, 0, 1, 0, 0, 0]])";
std::string map_json(const std::string& fields) { return R"({"dt": 0.4, "agents": [], "map": {)" + fields + "}}"; }
const std::string kH = R"("homography": [[1, 0, 0], [0, 1, 0], [0, 0, 1]])";

class JsonSceneMalformed : public ::testing::TestWithParam<Malformed> {};

TEST_P(JsonSceneMalformed, IsAnErrorNamingTheProblem) {
  write_file(temp_dir() + "/map_24.bin", std::string(24, '\x01'));
  auto s = parse_json_scene(GetParam().text, temp_dir(), "case.json");
  ASSERT_FALSE(s.ok()) << GetParam().name;
  EXPECT_EQ(s.status().code(), GetParam().code) << s.status();
  EXPECT_NE(s.status().message().find(GetParam().message), std::string::npos) << s.status();
  EXPECT_EQ(s.status().message().rfind("case.json: ", 0), 0u) << s.status();
}

INSTANTIATE_TEST_SUITE_P(
    Inputs, JsonSceneMalformed,
    ::testing::Values(
        Malformed{"empty", "", "not valid JSON"},
        Malformed{"truncated", R"({"dt": 0.4, "agents": [)", "not valid JSON"},
        Malformed{"nan_literal", agent_json(R"({"id": "1", "type": "P", "first_timestep": 0, "states": [[NaN]]})"),
                  "not valid JSON"},
        Malformed{"top_level_array", "[]", "top level: expected an object"},
        Malformed{"unknown_top_field", R"({"dt": 0.4, "agents": [], "agnets": []})", "unknown field 'agnets'"},
        Malformed{"missing_dt", R"({"agents": []})", "missing field 'dt'"},
        Malformed{"dt_string", R"({"dt": "0.4", "agents": []})", "dt: expected a number, got string"},
        Malformed{"dt_zero", R"({"dt": 0, "agents": []})", "dt: must be positive"},
        Malformed{"dt_overflow", R"({"dt": 1e999, "agents": []})", "number overflow"},
        Malformed{"missing_agents", R"({"dt": 0.4})", "missing field 'agents'"},
        Malformed{"agents_object", R"({"dt": 0.4, "agents": {}})", "agents: expected an array, got object"},
        Malformed{"agent_not_object", agent_json("3"), "agents[0]: expected an object, got number"},
        Malformed{"missing_id", agent_json(R"({"type": "P", "first_timestep": 0, "states": )" + kRows + "}"),
                  "agents[0]: missing field 'id'"},
        Malformed{"id_number", agent_json(R"({"id": 7, "type": "P", "first_timestep": 0, "states": )" + kRows + "}"),
                  "agents[0].id: expected a string, got number"},
        Malformed{"id_empty", agent_json(R"({"id": "", "type": "P", "first_timestep": 0, "states": )" + kRows + "}"),
                  "agents[0].id: empty string"},
        Malformed{"missing_type", agent_json(R"({"id": "1", "first_timestep": 0, "states": )" + kRows + "}"),
                  "agents[0]: missing field 'type'"},
        Malformed{"missing_first_timestep", agent_json(R"({"id": "1", "type": "P", "states": )" + kRows + "}"),
                  "missing field 'first_timestep'"},
        Malformed{"first_timestep_float",
                  agent_json(R"({"id": "1", "type": "P", "first_timestep": 1.5, "states": )" + kRows + "}"),
                  "agents[0].first_timestep: expected an integer"},
        Malformed{"first_timestep_negative",
                  agent_json(R"({"id": "1", "type": "P", "first_timestep": -1, "states": )" + kRows + "}"),
                  "agents[0].first_timestep: -1 is outside"},
        Malformed{"missing_states", agent_json(R"({"id": "1", "type": "P", "first_timestep": 0})"),
                  "missing field 'states'"},
        Malformed{"states_empty", agent_json(R"({"id": "1", "type": "P", "first_timestep": 0, "states": []})"),
                  "agents[0].states: no state rows"},
        Malformed{"states_flat", agent_json(R"({"id": "1", "type": "P", "first_timestep": 0, "states": [1, 2]})"),
                  "agents[0].states[0]: expected an array of numbers, got number"},
        Malformed{"states_ragged",
                  agent_json(R"({"id": "1", "type": "P", "first_timestep": 0, "states": [[0, 0, 1], [0, 0]]})"),
                  "agents[0].states[1]: 2 numbers, row 0 has 3 (ragged states)"},
        Malformed{"state_string_nan",
                  agent_json(R"({"id": "1", "type": "P", "first_timestep": 0, "states": [[0, "NaN"]]})"),
                  "agents[0].states[0][1]: expected a number, got string"},
        Malformed{"state_null", agent_json(R"({"id": "1", "type": "P", "first_timestep": 0, "states": [[0, null]]})"),
                  "agents[0].states[0][1]: expected a number, got null"},
        Malformed{"state_infinite",
                  agent_json(R"({"id": "1", "type": "P", "first_timestep": 0, "states": [[0, -1e999]]})"),
                  "number overflow"},
        Malformed{
            "is_robot_int",
            agent_json(R"({"id": "1", "type": "P", "first_timestep": 0, "is_robot": 1, "states": )" + kRows + "}"),
            "agents[0].is_robot: expected a boolean"},
        Malformed{"unknown_agent_field",
                  agent_json(R"({"id": "1", "type": "P", "first_timestep": 0, "state": [], "states": )" + kRows + "}"),
                  "agents[0]: unknown field 'state'"},
        Malformed{"duplicate_id",
                  agent_json(R"({"id": "1", "type": "P", "first_timestep": 0, "states": )" + kRows +
                             R"(}, {"id": "1", "type": "P", "first_timestep": 0, "states": )" + kRows + "}"),
                  "agents[1].id: duplicate id '1'"},
        Malformed{"map_not_object", R"({"dt": 0.4, "agents": [], "map": []})", "map: expected an object, got array"},
        Malformed{"map_missing_homography",
                  map_json(R"("channels": 2, "size_x": 3, "size_y": 4, "data_file": "map_24.bin")"),
                  "map: missing field 'homography'"},
        Malformed{
            "map_homography_2x3",
            map_json(
                R"("homography": [[1, 0, 0], [0, 1, 0]], "channels": 2, "size_x": 3, "size_y": 4, "data_file": "map_24.bin")"),
            "map.homography: expected a 3x3 array"},
        Malformed{
            "map_homography_string",
            map_json(
                R"("homography": [[1, 0, 0], [0, "1", 0], [0, 0, 1]], "channels": 2, "size_x": 3, "size_y": 4, "data_file": "map_24.bin")"),
            "map.homography[1][1]: expected a number"},
        Malformed{"map_channels_zero",
                  map_json(kH + R"(, "channels": 0, "size_x": 3, "size_y": 4, "data_file": "map_24.bin")"),
                  "map.channels: 0 is outside"},
        Malformed{"map_size_float",
                  map_json(kH + R"(, "channels": 2, "size_x": 3.5, "size_y": 4, "data_file": "map_24.bin")"),
                  "map.size_x: expected an integer"},
        Malformed{"map_missing_data_file", map_json(kH + R"(, "channels": 2, "size_x": 3, "size_y": 4)"),
                  "map: missing field 'data_file'"},
        Malformed{"map_unknown_file",
                  map_json(kH + R"(, "channels": 2, "size_x": 3, "size_y": 4, "data_file": "nope.bin")"),
                  "map.data_file: cannot open", StatusCode::not_found},
        Malformed{"map_wrong_size",
                  map_json(kH + R"(, "channels": 2, "size_x": 3, "size_y": 5, "data_file": "map_24.bin")"),
                  "has 24 bytes, channels * size_x * size_y = 30"},
        Malformed{"map_unknown_field",
                  map_json(kH + R"(, "channels": 2, "size_x": 3, "size_y": 4, "data_file": "map_24.bin", "layer": 1)"),
                  "map: unknown field 'layer'"},
        Malformed{"map_layers_not_array",
                  map_json(kH + R"(, "channels": 2, "size_x": 3, "size_y": 4, "data_file": "map_24.bin", "layers": 1)"),
                  "map.layers: expected an array of strings, got number"},
        Malformed{
            "map_layers_count",
            map_json(kH + R"(, "channels": 2, "size_x": 3, "size_y": 4, "data_file": "map_24.bin", "layers": ["a"])"),
            "map.layers: 1 names for 2 channels"},
        Malformed{
            "map_layers_empty_name",
            map_json(kH +
                     R"(, "channels": 2, "size_x": 3, "size_y": 4, "data_file": "map_24.bin", "layers": ["a", ""])"),
            "map.layers[1]: empty string"}),
    [](const ::testing::TestParamInfo<Malformed>& info) { return std::string(info.param.name); });

TEST(JsonSceneReader, ValidMapIsRead) {
  write_file(temp_dir() + "/map_24.bin", std::string(24, '\x07'));
  auto s = parse_json_scene(map_json(kH + R"(, "channels": 2, "size_x": 3, "size_y": 4, "data_file": "map_24.bin")"),
                            temp_dir());
  ASSERT_TRUE(s.ok()) << s.status();
  ASSERT_TRUE(s->has_map);
  EXPECT_EQ(s->map_data, std::vector<uint8_t>(24, 7));
  EXPECT_TRUE(s->map_layers.empty());
}

TEST(JsonSceneReader, MapLayerNamesRoundTrip) {
  write_file(temp_dir() + "/map_24.bin", std::string(24, '\x07'));
  auto s = parse_json_scene(map_json(kH + R"(, "channels": 2, "size_x": 3, "size_y": 4, "data_file": "map_24.bin", )"
                                          R"("layers": ["drivable area", "lane divider"])"),
                            temp_dir());
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_EQ(s->map_layers, (std::vector<std::string>{"drivable area", "lane divider"}));
  auto back = parse_json_scene(scene_to_json(*s, "map_24.bin"), temp_dir());
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->map_layers, s->map_layers);
}

TEST(JsonSceneReader, MissingFileIsNotFound) {
  auto s = read_json_scene("/nonexistent/scene.json");
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.status().code(), StatusCode::not_found);
}

}  // namespace
}  // namespace trajrt::data
