// The restricted reader of Trajectron++'s processed environments
// (tools/data/trajectron_pickle_reader.h): small pickles built byte by byte here
// (the header mapping, C and Fortran order, refused globals, dtypes and opcodes),
// and the five ../shared/trajectron/processed/*_test.pkl files against the raw
// text files they were made from, whole, truncated and corrupted.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>
#include <string>
#include <vector>

#include "eth_ucy_reader.h"
#include "trajectron_pickle_reader.h"

namespace trajrt::data {
namespace {

// Writes pickle opcodes (protocol 4, the subset process_data.py's files use).
class PickleWriter {
 public:
  PickleWriter() { bytes_ = {0x80, 4}; }
  PickleWriter& op(uint8_t code) { return bytes_.push_back(code), *this; }
  PickleWriter& str(const std::string& s) {
    op(0x8c).op(static_cast<uint8_t>(s.size()));
    bytes_.insert(bytes_.end(), s.begin(), s.end());
    return *this;
  }
  PickleWriter& raw_bytes(const std::vector<uint8_t>& b) {
    op('B');
    for (int i = 0; i < 4; ++i) op(static_cast<uint8_t>(b.size() >> (8 * i)));
    bytes_.insert(bytes_.end(), b.begin(), b.end());
    return *this;
  }
  PickleWriter& integer(uint8_t v) { return op('K').op(v); }
  PickleWriter& floating(double v) {
    uint64_t bits;
    std::memcpy(&bits, &v, 8);
    op('G');
    for (int i = 7; i >= 0; --i) op(static_cast<uint8_t>(bits >> (8 * i)));
    return *this;
  }
  PickleWriter& global(const std::string& module, const std::string& name) { return str(module).str(name).op(0x93); }
  // cls() followed by BUILD with the dict the caller writes between mark and end_object().
  PickleWriter& new_object(const std::string& module, const std::string& name) {
    return global(module, name).op(')').op(0x81).op('}').op('(');
  }
  PickleWriter& end_object() { return op('u').op('b'); }
  PickleWriter& dtype(const std::string& name, const std::string& order = "<") {
    global("numpy", "dtype").str(name).op(0x89).op(0x88).op(0x87).op('R');
    return op('(').integer(3).str(order).op('N').op('N').op('N').integer(0).integer(0).integer(0).op('t').op('b');
  }
  PickleWriter& scalar_i2(int16_t v) {
    global("numpy.core.multiarray", "scalar").dtype("i2");
    const std::vector<uint8_t> b = {static_cast<uint8_t>(v & 0xff), static_cast<uint8_t>((v >> 8) & 0xff)};
    return op('C').op(2).append(b).op(0x86).op('R');
  }
  // dill._dill._create_array(_reconstruct, (ndarray, (0,), b'b'), (1, shape, dtype, fortran, data), None)
  PickleWriter& array(size_t rows, size_t cols, bool fortran, const std::vector<double>& values,
                      const std::string& dt = "f8") {
    global("dill._dill", "_create_array").op('(');
    global("numpy.core.multiarray", "_reconstruct");
    global("numpy", "ndarray").integer(0).op(0x85).op('C').op(1).op('b').op(0x87);
    op('(').integer(1).integer(static_cast<uint8_t>(rows)).integer(static_cast<uint8_t>(cols)).op(0x86).dtype(dt);
    op(fortran ? 0x88 : 0x89);
    std::vector<uint8_t> data(values.size() * 8);
    std::memcpy(data.data(), values.data(), data.size());
    return raw_bytes(data).op('t').op('N').op('t').op('R');
  }
  PickleWriter& append(const std::vector<uint8_t>& b) {
    bytes_.insert(bytes_.end(), b.begin(), b.end());
    return *this;
  }
  std::vector<uint8_t> stop() {
    std::vector<uint8_t> out = bytes_;
    out.push_back('.');
    return out;
  }

 private:
  std::vector<uint8_t> bytes_;
};

const std::vector<std::pair<std::string, std::string>> kHeader = {{"position", "x"},     {"position", "y"},
                                                                  {"velocity", "x"},     {"velocity", "y"},
                                                                  {"acceleration", "x"}, {"acceleration", "y"}};

// An environment with one scene ("tiny", dt 0.4) holding one PEDESTRIAN node "7"
// starting at timestep 3 whose data has `header` columns and `values` (rows x 6).
// `environment_fields` and `scene_fields` may write more (key, value) pairs into the
// Environment's and the Scene's dicts.
std::vector<uint8_t> tiny_environment(const std::vector<std::pair<std::string, std::string>>& header, size_t rows,
                                      bool fortran, const std::vector<double>& values,
                                      const std::function<void(PickleWriter&)>& environment_fields = {},
                                      const std::function<void(PickleWriter&)>& scene_fields = {}) {
  PickleWriter w;
  w.new_object("environment.environment", "Environment");
  if (environment_fields) environment_fields(w);
  w.str("scenes").op(']').op('(');
  w.new_object("environment.scene", "Scene").str("name").str("tiny").str("dt").floating(0.4);
  if (scene_fields) scene_fields(w);
  w.str("map").op('N').str("nodes").op(']').op('(');
  w.new_object("environment.node", "Node").str("id").str("7").str("first_timestep").scalar_i2(3);
  w.str("type").new_object("environment.node_type", "NodeType").str("name").str("PEDESTRIAN").end_object();
  w.str("is_robot").op(0x89);
  w.str("data").new_object("environment.data_structures", "DoubleHeaderNumpyArray");
  w.str("data").array(rows, header.size(), fortran, values).str("header").op(']').op('(');
  for (const auto& [q, a] : header) w.str(q).str(a).op(0x86);
  w.op('e').end_object();  // header list, DoubleHeaderNumpyArray
  w.end_object();          // Node
  w.op('e').end_object();  // nodes, Scene
  w.op('e').end_object();  // scenes, Environment
  return w.stop();
}

Result<std::vector<OwnedScene>> read(const std::vector<uint8_t>& bytes) {
  return read_trajectron_pickle_bytes(bytes.data(), bytes.size(), "test.pkl");
}

void expect_error(const std::vector<uint8_t>& bytes, const std::string& message) {
  auto r = read(bytes);
  ASSERT_FALSE(r.ok()) << "read a pickle that should fail with: " << message;
  EXPECT_NE(r.status().message().find(message), std::string::npos) << r.status().message();
}

TEST(TrajectronPickle, TinyEnvironmentInBothOrders) {
  // Row r, column c holds 10 r + c; both layouts must give the same states.
  std::vector<double> c_order, f_order;
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 6; ++c) c_order.push_back(10 * r + c);
  for (int c = 0; c < 6; ++c)
    for (int r = 0; r < 2; ++r) f_order.push_back(10 * r + c);
  for (bool fortran : {false, true}) {
    auto scenes = read(tiny_environment(kHeader, 2, fortran, fortran ? f_order : c_order));
    ASSERT_TRUE(scenes.ok()) << scenes.status();
    ASSERT_EQ(scenes->size(), 1u);
    const OwnedScene& s = (*scenes)[0];
    EXPECT_EQ(s.name, "tiny");
    EXPECT_EQ(s.dt, 0.4);
    EXPECT_EQ(s.timesteps, 5);
    ASSERT_EQ(s.agents.size(), 1u);
    const OwnedAgent& a = s.agents[0];
    EXPECT_EQ(a.id, "7");
    EXPECT_EQ(a.type, "PEDESTRIAN");
    EXPECT_EQ(a.first_timestep, 3);
    EXPECT_FALSE(a.is_robot);
    EXPECT_EQ(a.states, c_order);
  }
}

TEST(TrajectronPickle, HeaderOrderMapsToTrajrtStateOrder) {
  // Columns stored as (acceleration y, ..., position x): the reader reorders them.
  std::vector<std::pair<std::string, std::string>> reversed(kHeader.rbegin(), kHeader.rend());
  const std::vector<double> stored = {5, 4, 3, 2, 1, 0};  // one row, C order
  auto scenes = read(tiny_environment(reversed, 1, false, stored));
  ASSERT_TRUE(scenes.ok()) << scenes.status();
  EXPECT_EQ((*scenes)[0].agents[0].states, (std::vector<double>{0, 1, 2, 3, 4, 5}));

  auto missing = kHeader;
  missing[3] = {"heading", "x"};
  expect_error(tiny_environment(missing, 1, false, stored), "data has no column (velocity, y)");
}

TEST(TrajectronPickle, StandardizationIsKeptWithEveryScene) {
  const std::vector<double> row = {0, 1, 2, 3, 4, 5};
  // {"PEDESTRIAN": {"velocity": {"x": {"mean": 0, "std": 2.5}}}}: EMPTY_DICT MARK ... SETITEMS per level.
  auto stats = [](PickleWriter& w) {
    w.str("standardization").op('}').op('(').str("PEDESTRIAN").op('}').op('(').str("velocity").op('}').op('(');
    w.str("x").op('}').op('(').str("mean").integer(0).str("std").floating(2.5).op('u').op('u').op('u').op('u');
  };
  auto scenes = read(tiny_environment(kHeader, 1, false, row, stats));
  ASSERT_TRUE(scenes.ok()) << scenes.status();
  ASSERT_EQ((*scenes)[0].statistics.size(), 1u);
  const StateStatistics& st = (*scenes)[0].statistics[0];
  EXPECT_EQ(st.type + " " + st.quantity + " " + st.axis, "PEDESTRIAN velocity x");
  EXPECT_EQ(st.mean, 0.0);
  EXPECT_EQ(st.std, 2.5);

  // Without one: no statistics (raw-file-like); a malformed one is an error naming it.
  auto none = read(tiny_environment(kHeader, 1, false, row));
  ASSERT_TRUE(none.ok()) << none.status();
  EXPECT_TRUE((*none)[0].statistics.empty());
  expect_error(tiny_environment(kHeader, 1, false, row, [](PickleWriter& w) { w.str("standardization").op(']'); }),
               "'standardization' is not a dict");
  auto no_std = [](PickleWriter& w) {
    w.str("standardization").op('}').op('(').str("PEDESTRIAN").op('}').op('(').str("velocity").op('}').op('(');
    w.str("x").op('}').op('(').str("mean").integer(0).op('u').op('u').op('u').op('u');
  };
  expect_error(tiny_environment(kHeader, 1, false, row, no_std), "'standardization' is not a dict");
}

TEST(TrajectronPickle, RefusesEveryOtherGlobalByName) {
  for (const auto& [module, name] : std::vector<std::pair<std::string, std::string>>{{"os", "system"},
                                                                                     {"builtins", "eval"},
                                                                                     {"subprocess", "Popen"},
                                                                                     {"numpy", "frombuffer"},
                                                                                     {"environment.node", "MultiNode"},
                                                                                     {"dill._dill", "_load_type"},
                                                                                     {"collections", "defaultdict"}}) {
    PickleWriter w;
    w.global(module, name).str("echo hi").op(0x85).op('R');
    expect_error(w.stop(), "pickle names global '" + module + "." + name +
                               "', which a Trajectron++ environment does not contain");
  }
  // The same by the text GLOBAL opcode of protocols 0-3.
  std::vector<uint8_t> old = {'c'};
  for (char ch : std::string("posix\nsystem\n")) old.push_back(static_cast<uint8_t>(ch));
  old.push_back('.');
  expect_error(old, "pickle names global 'posix.system'");
}

TEST(TrajectronPickle, RefusesWhatTheFilesDoNotUse) {
  expect_error(PickleWriter().dtype("f4").stop(), "numpy dtype 'f4' is not supported");
  expect_error(PickleWriter().dtype("f8", ">").stop(), "byte order '>' is not supported");
  expect_error(PickleWriter().op('P').stop(), "opcode 0x50 is not one");  // PERSID
  expect_error(PickleWriter().op('i').stop(), "opcode 0x69 is not one");  // INST
  expect_error(PickleWriter().global("environment.node", "Node").op(')').op('R').stop(), "cannot be called");
  // A list holding itself reads (the arena owns it: no leak, no recursion), then is refused.
  expect_error(PickleWriter().op(']').op(']').op('a').op(0x94).op('h').op(0).op('a').stop(), "is a list");
  // An array whose bytes do not match its shape.
  std::vector<uint8_t> bad = tiny_environment(kHeader, 2, false, std::vector<double>(11, 0.0));
  expect_error(bad, "numpy array of 12 elements holds 88 bytes");
  expect_error(tiny_environment(kHeader, 1, false, {0, 0, NAN, 0, 0, 0}), "non-finite state at row 0 (velocity, x)");
  expect_error(PickleWriter().op(']').stop(), "is a list, not an environment.environment.Environment");
}

// The scene's 'timesteps' bounds its nodes. A value no count can be (found by
// fuzz_trajectron_pickle: -8.4e298 reached a double-to-long conversion, UB) is refused.
TEST(TrajectronPickle, SceneTimestepsBoundTheNodes) {
  const std::vector<double> row = {0, 1, 2, 3, 4, 5};
  auto with_timesteps = [&](double t) {
    return tiny_environment(kHeader, 1, false, row, {}, [t](PickleWriter& w) { w.str("timesteps").floating(t); });
  };
  EXPECT_TRUE(read(with_timesteps(4)).ok());  // node "7" is at timestep 3
  expect_error(with_timesteps(3), "node '7' ends at timestep 3, past the scene's 3 timesteps");
  for (double hostile : {-8.37116e+298, -1.0, 1e300, double(NAN), double(INFINITY)})
    expect_error(with_timesteps(hostile), "'timesteps' is not a count in [0, 100000001]");
}

TEST(TrajectronPickle, TruncatedTinyPicklesFail) {
  const std::vector<uint8_t> whole = tiny_environment(kHeader, 1, false, {0, 1, 2, 3, 4, 5});
  ASSERT_TRUE(read(whole).ok());
  for (size_t n = 0; n < whole.size(); ++n) {
    const std::vector<uint8_t> prefix(whole.begin(), whole.begin() + static_cast<long>(n));
    EXPECT_FALSE(read(prefix).ok()) << "prefix of " << n << " bytes";
  }
}

// ---- The processed files of ../shared ----

std::string processed(const std::string& set) {
  return std::string(TRAJRT_SHARED_DIR) + "/trajectron/processed/" + set + "_test.pkl";
}

std::vector<uint8_t> file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<uint8_t>(std::istreambuf_iterator<char>(in), {});
}

struct SetFiles {
  const char* set;
  std::vector<const char*> raw;  // in the environment's scene order
  std::vector<size_t> nodes;
};
const std::vector<SetFiles> kSets = {{"eth", {"eth/test/biwi_eth.txt"}, {360}},
                                     {"hotel", {"hotel/test/biwi_hotel.txt"}, {389}},
                                     {"univ", {"univ/test/students001.txt", "univ/test/students003.txt"}, {415, 434}},
                                     {"zara1", {"zara1/test/crowds_zara01.txt"}, {148}},
                                     {"zara2", {"zara2/test/crowds_zara02.txt"}, {204}}};

// The pickle holds process_data.py's states: the same nodes as the raw reader's
// central derivative, positions equal up to the centring mean (pandas sums the
// rows pairwise in its quicksorted order, the raw reader in file order: a constant
// offset of < 1e-13 m per scene), velocities and accelerations up to that rounding.
TEST(TrajectronPickle, ProcessedFilesMatchTheRawFiles) {
  for (const SetFiles& f : kSets) {
    auto scenes = read_trajectron_pickle(processed(f.set));
    ASSERT_TRUE(scenes.ok()) << scenes.status();
    ASSERT_EQ(scenes->size(), f.raw.size()) << f.set;
    for (size_t s = 0; s < f.raw.size(); ++s) {
      const OwnedScene& pk = (*scenes)[s];
      EXPECT_EQ(pk.name, std::string(f.set) + "_test");
      EXPECT_EQ(pk.dt, 0.4);
      auto raw = read_eth_ucy(std::string(TRAJRT_SHARED_DIR) + "/trajectron/raw/" + f.raw[s], Derivative::central);
      ASSERT_TRUE(raw.ok()) << raw.status();
      ASSERT_EQ(pk.agents.size(), f.nodes[s]) << f.raw[s];
      ASSERT_EQ(raw->agents.size(), f.nodes[s]) << f.raw[s];
      EXPECT_EQ(pk.timesteps, raw->timesteps) << f.raw[s];
      std::map<std::string, const OwnedAgent*> by_id;
      for (const OwnedAgent& a : raw->agents) by_id[a.id] = &a;
      double max_pos = 0, max_deriv = 0;
      for (const OwnedAgent& a : pk.agents) {
        ASSERT_TRUE(by_id.count(a.id)) << f.raw[s] << ": node " << a.id;
        const OwnedAgent& r = *by_id[a.id];
        EXPECT_EQ(a.first_timestep, r.first_timestep) << a.id;
        EXPECT_EQ(a.type, "PEDESTRIAN");
        ASSERT_EQ(a.states.size(), r.states.size()) << a.id;
        for (size_t i = 0; i < a.states.size(); ++i) {
          const double d = std::fabs(a.states[i] - r.states[i]);
          (i % 6 < 2 ? max_pos : max_deriv) = std::max(i % 6 < 2 ? max_pos : max_deriv, d);
        }
      }
      std::printf("%s: %zu nodes, max |position| difference %.3g m, |velocity, acceleration| %.3g\n", f.raw[s],
                  pk.agents.size(), max_pos, max_deriv);
      EXPECT_LT(max_pos, 1e-13) << f.raw[s];
      EXPECT_LT(max_deriv, 1e-12) << f.raw[s];
    }
  }
}

// Every prefix of a real file fails (here the first 3000 bytes and 300 spread over
// the rest), and corrupting bytes anywhere gives a result or an error, never a crash.
TEST(TrajectronPickle, TruncatedAndCorruptProcessedFiles) {
  const std::vector<uint8_t> whole = file_bytes(processed("eth"));
  ASSERT_GT(whole.size(), 100000u);
  auto prefix_fails = [&](size_t n) {
    auto r = read_trajectron_pickle_bytes(whole.data(), n, "eth_test.pkl");
    EXPECT_FALSE(r.ok()) << "prefix of " << n << " bytes read";
  };
  for (size_t n = 0; n < 3000; ++n) prefix_fails(n);
  for (size_t k = 0; k < 300; ++k) prefix_fails(3000 + k * (whole.size() - 3001) / 300);
  size_t refused = 0;
  for (size_t k = 0; k < 400; ++k) {
    std::vector<uint8_t> bad = whole;
    const size_t at = (k * 7919 * 104729) % bad.size();
    bad[at] ^= static_cast<uint8_t>(1 + k % 255);
    refused += !read_trajectron_pickle_bytes(bad.data(), bad.size(), "corrupt.pkl").ok();
  }
  std::printf("corrupted eth_test.pkl: %zu of 400 single-byte corruptions refused\n", refused);
  EXPECT_GT(refused, 0u);
}

TEST(TrajectronPickle, MissingFile) {
  auto r = read_trajectron_pickle("/nonexistent/eth_test.pkl");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("cannot open /nonexistent/eth_test.pkl"), std::string::npos);
}

}  // namespace
}  // namespace trajrt::data
