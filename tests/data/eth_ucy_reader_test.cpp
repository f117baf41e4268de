// The raw ETH/UCY reader reproduces process_data.py: the golden files carry the
// scene the original built from the same raw file (central derivative).
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "eth_ucy_reader.h"
#include "golden_file.h"

namespace trajrt::data {
namespace {

struct RawAndGolden {
  const char* raw;
  const char* golden;
};

class EthUcyReader : public ::testing::TestWithParam<RawAndGolden> {};

TEST_P(EthUcyReader, MatchesTheOriginalPreprocessing) {
  const std::string shared = TRAJRT_SHARED_DIR;
  auto scene = read_eth_ucy(shared + "/trajectron/raw/" + GetParam().raw, Derivative::central);
  ASSERT_TRUE(scene.ok()) << scene.status();
  auto golden = golden::GoldenFile::load(shared + "/trajectron/goldens/" + GetParam().golden);
  ASSERT_TRUE(golden.ok()) << golden.status();
  std::map<std::string, const OwnedAgent*> ours;
  for (const OwnedAgent& a : scene->agents) ours[a.id] = &a;
  ASSERT_EQ(ours.size(), golden->nodes.size());
  double max_err = 0;
  for (const golden::GoldenNode& n : golden->nodes) {
    auto it = ours.find(n.id);
    ASSERT_NE(it, ours.end()) << "missing node " << n.id;
    const OwnedAgent& a = *it->second;
    EXPECT_EQ(a.first_timestep, n.first_timestep) << n.id;
    ASSERT_EQ(a.states.size(), n.states.size()) << n.id;
    for (size_t k = 0; k < n.states.size(); ++k) max_err = std::max(max_err, std::fabs(a.states[k] - n.states[k]));
  }
  std::cout << GetParam().raw << ": max |state - golden| = " << max_err << "\n";
  EXPECT_LT(max_err, 1e-7);  // the golden prints 9 significant digits
}

INSTANTIATE_TEST_SUITE_P(
    Scenes, EthUcyReader,
    ::testing::Values(RawAndGolden{"eth/test/biwi_eth.txt", "eth_vel/eth_test_biwi_eth.json"},
                      RawAndGolden{"hotel/test/biwi_hotel.txt", "hotel_vel/hotel_test_biwi_hotel.json"},
                      RawAndGolden{"zara1/test/crowds_zara01.txt", "zara1_vel/zara1_test_crowds_zara01.json"}));

TEST(Derivatives, CentralIsNumpyGradientAndCausalIsBackward) {
  const double x[] = {0.0, 1.0, 4.0, 9.0};
  double d[4];
  derivative_of(x, 4, 0.5, Derivative::central, d);
  EXPECT_DOUBLE_EQ(d[0], 2.0);   // (1 - 0) / 0.5
  EXPECT_DOUBLE_EQ(d[1], 4.0);   // (4 - 0) / 1.0
  EXPECT_DOUBLE_EQ(d[2], 8.0);   // (9 - 1) / 1.0
  EXPECT_DOUBLE_EQ(d[3], 10.0);  // (9 - 4) / 0.5
  derivative_of(x, 4, 0.5, Derivative::causal, d);
  EXPECT_DOUBLE_EQ(d[0], 2.0);
  EXPECT_DOUBLE_EQ(d[1], 2.0);
  EXPECT_DOUBLE_EQ(d[2], 6.0);
  EXPECT_DOUBLE_EQ(d[3], 10.0);
}

TEST(EthUcyReaderErrors, BadFilesGetMessages) {
  EXPECT_EQ(read_eth_ucy("/nonexistent.txt", Derivative::central).status().code(), StatusCode::io_error);
  const std::string path = ::testing::TempDir() + "/bad_scene.txt";
  FILE* f = std::fopen(path.c_str(), "w");
  std::fputs("10\t1\t0.5\n", f);
  std::fclose(f);
  EXPECT_EQ(read_eth_ucy(path, Derivative::central).status().code(), StatusCode::invalid_argument);
  f = std::fopen(path.c_str(), "w");
  std::fputs("10\t1\t0.5\t1\n30\t1\t0.7\t1\n", f);  // a gap in track 1
  std::fclose(f);
  auto s = read_eth_ucy(path, Derivative::central);
  EXPECT_EQ(s.status().code(), StatusCode::invalid_argument);
  EXPECT_NE(s.status().message().find("contiguous"), std::string::npos);
  // Two tracks 1e10 steps apart: the second's first timestep is no int (it wrapped before).
  f = std::fopen(path.c_str(), "w");
  std::fputs("0\t1\t0.5\t1\n10\t1\t0.7\t1\n100000000000\t2\t0.5\t1\n100000000010\t2\t0.7\t1\n", f);
  std::fclose(f);
  s = read_eth_ucy(path, Derivative::central);
  EXPECT_EQ(s.status().code(), StatusCode::invalid_argument);
  EXPECT_NE(s.status().message().find("frames span 10000000001 steps, more than 100000000"), std::string::npos)
      << s.status().message();
}

}  // namespace
}  // namespace trajrt::data
