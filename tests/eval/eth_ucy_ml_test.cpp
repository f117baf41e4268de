// The 10 released ETH/UCY models, each run by trajrt on its own raw test split with the
// central derivative (as the published table), give the published most-likely ADE/FDE
// to its four printed digits: within half a unit of the last digit plus 1e-5 for the
// float32 arithmetic. The published values are parsed from ../shared/docs/published.md,
// as is the argmax-z path the original gives on ETH.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "../graph/test_files.h"
#include "eth_ucy_reader.h"
#include "evaluation.h"

namespace trajrt::eval {
namespace {

// Half a unit of the fourth printed digit plus 1e-5 for float32 (zara1_vel's FDE,
// 0.7924489 against 0.7925, is the closest call). The ETH argmax-z path is printed to
// four digits too and held the same way.
constexpr double kPrintedDigitTolerance = 0.5e-4 + 1e-5;

std::string shared_dir() { return TRAJRT_SHARED_DIR; }
std::string published_md() { return shared_dir() + "/docs/published.md"; }

// {family: {row label: {data set: value}}} from the "## <family> models" tables.
using PublishedTables = std::map<std::string, std::map<std::string, std::map<std::string, double>>>;

std::vector<std::string> table_cells(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream ss(line.substr(1));
  std::string cell;
  while (std::getline(ss, cell, '|')) {
    const size_t a = cell.find_first_not_of(' '), b = cell.find_last_not_of(' ');
    cells.push_back(a == std::string::npos ? "" : cell.substr(a, b - a + 1));
  }
  return cells;
}

PublishedTables parse_published_tables(std::istream& in) {
  PublishedTables out;
  std::string line, family;
  std::vector<std::string> datasets;
  const std::regex section("^## (\\S+) models\\b.*");
  const std::regex number("^-?[0-9]+\\.[0-9]+$");
  while (std::getline(in, line)) {
    std::smatch m;
    if (line.rfind("## ", 0) == 0) {
      family = std::regex_match(line, m, section) ? m[1].str() : "";
      datasets.clear();
      continue;
    }
    if (family.empty() || line.rfind("|", 0) != 0) continue;
    std::vector<std::string> cells = table_cells(line);
    if (cells.empty()) continue;
    if (cells[0] == "metric") {
      datasets.assign(cells.begin() + 1, cells.end());
      continue;
    }
    for (size_t i = 1; i < cells.size() && i <= datasets.size(); ++i)
      if (std::regex_match(cells[i], number)) out[family][cells[0]][datasets[i - 1]] = std::stod(cells[i]);
  }
  return out;
}

// The original's argmax-z ADE/FDE on ETH, per family, from the prose line
// "The argmax-z path ...: ADE/FDE a / b (attention_radius_3), c / d (vel)."
std::map<std::string, std::pair<double, double>> parse_eth_argmax_z(std::istream& in) {
  std::map<std::string, std::pair<double, double>> out;
  const std::regex pair("([0-9]+\\.[0-9]+) / ([0-9]+\\.[0-9]+)\\s*\\((attention_radius_3|vel)\\)");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t at = text.find("The argmax-z path");
  if (at == std::string::npos) return out;
  const std::string paragraph = text.substr(at, text.find("\n\n", at) - at);
  for (std::sregex_iterator it(paragraph.begin(), paragraph.end(), pair), end; it != end; ++it)
    out[(*it)[3].str()] = {std::stod((*it)[1].str()), std::stod((*it)[2].str())};
  return out;
}

const PublishedTables& published() {
  static const PublishedTables tables = [] {
    std::ifstream in(published_md());
    return parse_published_tables(in);
  }();
  return tables;
}

TEST(PublishedTablesParser, ReadsBothFamiliesOnFiveDataSets) {
  ASSERT_TRUE(std::ifstream(published_md()).good()) << "cannot read " << published_md();
  for (const char* family : {"attention_radius_3", "vel"})
    for (const char* row : {"ML ADE", "ML FDE", "best-of-20 ADE", "best-of-20 FDE", "KDE NLL"})
      EXPECT_EQ(published().at(family).at(row).size(), 5u) << family << " " << row;
  EXPECT_DOUBLE_EQ(published().at("vel").at("ML FDE").at("zara1"), 0.7925);  // the closest call
  std::ifstream in(published_md());
  EXPECT_EQ(parse_eth_argmax_z(in).size(), 2u);
}

TEST(PublishedTablesParser, SkipsProseAndForeignSections) {
  std::istringstream md(
      "# title\n| metric | a | b |\n| ML ADE | 9.0 | 9.0 |\n"
      "## vel models\n\n| metric | eth | hotel |\n|---|---|---|\n| ML ADE | 0.7082 | -0.2180 |\n"
      "## How each metric is computed\n| ML ADE | 1.0 | 2.0 |\n");
  const PublishedTables t = parse_published_tables(md);
  ASSERT_EQ(t.size(), 1u);
  ASSERT_EQ(t.at("vel").size(), 1u);
  EXPECT_DOUBLE_EQ(t.at("vel").at("ML ADE").at("eth"), 0.7082);
  EXPECT_DOUBLE_EQ(t.at("vel").at("ML ADE").at("hotel"), -0.2180);
}

using DatasetFamily = std::tuple<std::string, std::string>;  // (data set, family)

class PublishedMl : public ::testing::TestWithParam<DatasetFamily> {};

TEST_P(PublishedMl, EqualsThePublishedFourDigits) {
  const auto& [dataset, family] = GetParam();
  const std::string model_name = dataset + "_" + family;
  const auto& table = published();
  ASSERT_TRUE(table.count(family) && table.at(family).count("ML ADE") && table.at(family).count("ML FDE"))
      << published_md() << " has no ML ADE/FDE rows for the " << family << " models";
  const auto& ade_row = table.at(family).at("ML ADE");
  const auto& fde_row = table.at(family).at("ML FDE");
  ASSERT_TRUE(ade_row.count(dataset) && fde_row.count(dataset)) << published_md() << " has no " << dataset;

  auto model = Model::load(testing::model_path(model_name));
  ASSERT_TRUE(model.ok()) << model.status();
  std::string error;
  const auto datasets = eval::find_datasets(shared_dir() + "/trajectron/raw/" + dataset + "/test", error);
  ASSERT_EQ(datasets.size(), 1u) << error;
  EvalOptions options;
  options.bo20 = options.kde = false;
  EvalResult r;
  ASSERT_TRUE(evaluate_dataset(*model, datasets[0], data::Derivative::central, options, r, nullptr, nullptr).ok());
  const double ade = ade_row.at(dataset), fde = fde_row.at(dataset);
  std::printf("%s: ML ADE %.7f FDE %.7f (published %.4f %.4f; off by %.1e %.1e), argmax-z %.5f %.5f, n = %zu\n",
              model_name.c_str(), r.ml_ade.mean(), r.ml_fde.mean(), ade, fde, r.ml_ade.mean() - ade,
              r.ml_fde.mean() - fde, r.mlz_ade.mean(), r.mlz_fde.mean(), r.n);
  EXPECT_NEAR(r.ml_ade.mean(), ade, kPrintedDigitTolerance);
  EXPECT_NEAR(r.ml_fde.mean(), fde, kPrintedDigitTolerance);
  if (dataset == "eth") {
    std::ifstream in(published_md());
    const auto argmax_z = parse_eth_argmax_z(in);
    ASSERT_TRUE(argmax_z.count(family)) << published_md() << " gives no ETH argmax-z path for " << family;
    EXPECT_NEAR(r.mlz_ade.mean(), argmax_z.at(family).first, kPrintedDigitTolerance);
    EXPECT_NEAR(r.mlz_fde.mean(), argmax_z.at(family).second, kPrintedDigitTolerance);
  }
}

INSTANTIATE_TEST_SUITE_P(Released, PublishedMl,
                         ::testing::Combine(::testing::Values("eth", "hotel", "univ", "zara1", "zara2"),
                                            ::testing::Values("vel", "attention_radius_3")),
                         [](const ::testing::TestParamInfo<DatasetFamily>& param) {
                           return std::get<0>(param.param) + "_" + std::get<1>(param.param);
                         });

}  // namespace
}  // namespace trajrt::eval
