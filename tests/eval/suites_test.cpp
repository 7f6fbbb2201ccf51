// The suites through the library (eval/suites.h), on level 1 and one seed to stay quick: the
// tallies, the tables, the JSON report and the plots. Uses the default models (data/).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <sstream>

#include "eval/plot.h"
#include "eval/suites.h"
#include "eval/temp_dir.h"

namespace lost3dsg::sim {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;
using ::testing::Not;

SuiteOptions small(std::vector<std::string> profiles) {
  SuiteOptions options;
  options.seeds = 1;
  options.levels = {1};
  options.profiles = std::move(profiles);
  return options;
}

TEST(PaperSuite, TalliesTablesAndJson) {
  std::vector<std::string> seen;
  const PaperSuite suite =
      run_paper_suite(small({"default"}), [&](const std::string& what) { seen.push_back(what); });
  EXPECT_EQ(seen, std::vector<std::string>{"level1-seed1"});
  EXPECT_EQ(suite.seeds, 1);
  EXPECT_EQ(suite.table1.at("default").at(1).runs, 1);
  EXPECT_EQ(suite.table2.at("default").size(), 6u);  // the six LSF variants
  EXPECT_TRUE(suite.ablation_error.empty());
  EXPECT_TRUE(suite.footprints.empty());  // measured on level 2 only

  const json j = to_json(suite);
  EXPECT_EQ(j["suite"], "paper");
  EXPECT_EQ(j["table1"]["default"]["1"]["runs"], 1);
  EXPECT_EQ(j["table2"]["default"]["full LSF"], j["table1"]["default"]["1"]);
  EXPECT_FALSE(j.contains("ablation_error"));

  std::ostringstream text;
  print_paper_suite(text, suite);
  EXPECT_THAT(text.str(), HasSubstr("| 1 | paper | 3 | 3/3 (1.00) |"));
  EXPECT_THAT(text.str(), HasSubstr("| 1 | sim, `default` | 3.0 |"));
  EXPECT_THAT(text.str(), HasSubstr("## Table 2"));
  EXPECT_THAT(text.str(), Not(HasSubstr("## Memory footprint")));
  EXPECT_THAT(text.str(), HasSubstr("\n1 scenarios in "));
}

TEST(PaperSuite, ReportWritesTheJsonFileAndPrintsOneLine) {
  const TempDir dir;
  SuiteOptions options = small({"paper"});
  options.ablation = false;
  std::ostringstream out;
  report_paper_suite(options, {true, (dir.path() / "paper.json").string()}, out);
  const std::string printed_text = out.str();
  EXPECT_EQ(std::count(printed_text.begin(), printed_text.end(), '\n'), 1);
  const json printed = json::parse(printed_text);
  EXPECT_FALSE(printed.contains("table2"));
  std::ifstream file(dir.path() / "paper.json");
  EXPECT_EQ(json::parse(file), printed);
}

TEST(NoiseSuite, SweepsStreamTablesAndDrawPlots) {
  const TempDir dir;
  SuiteOptions options = small({"default"});
  options.plots = (dir.path() / "plots").string();
  options.write_chart = [](const Chart& chart, const std::filesystem::path& png) {
    write_line_chart(chart, png);
  };
  std::ostringstream tables;
  const NoiseSuite suite = run_noise_suite(options, {}, &tables);
  ASSERT_EQ(suite.sweeps.size(), 3u);
  EXPECT_EQ(suite.sweeps[0].name, "miss-rate");
  for (const SweepResult& sweep : suite.sweeps) {
    EXPECT_EQ(sweep.by_profile.at("default").size(), sweep.values.size()) << sweep.name;
    EXPECT_TRUE(std::filesystem::exists(sweep.png)) << sweep.name;
    EXPECT_THAT(tables.str(), HasSubstr("\n## " + sweep.name + " (levels pooled, 1 seeds)\n"));
    EXPECT_THAT(tables.str(), HasSubstr("![" + sweep.name + "](noise-" + sweep.name + ".png)"));
  }
  const json j = to_json(suite);
  EXPECT_EQ(j["suite"], "noise");
  EXPECT_EQ(j["sweeps"]["unknown-rate"]["default"].size(), 5u);
  EXPECT_EQ(j["sweeps"]["miss-rate"]["default"][0]["value"], 0.0);
}

TEST(Suites, BuildingBlocks) {
  const GeneratedRun g = generate_run(1, 2, suite_noise("low"));
  EXPECT_EQ(g.scenario.name, "level1-seed2");
  EXPECT_EQ(object_count(g.scenario.truth), 3);
  EXPECT_FALSE(g.stream.lines.empty());
  EXPECT_THROW(suite_noise("loud"), std::invalid_argument);
  EXPECT_THROW(write_json_report(json::object(), "/nonexistent/dir/r.json"), std::runtime_error);
  write_json_report(json::object(), "");  // nothing asked, nothing written
}

}  // namespace
}  // namespace lost3dsg::sim
