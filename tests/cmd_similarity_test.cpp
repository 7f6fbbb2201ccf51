// tests/cmd_similarity_test.cpp: `lost3dsg similarity` end to end, with the installed models.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sstream>

#include "tests/support/test_support.h"

namespace lost3dsg {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;
using testing::quoted;
using testing::TempDir;

testing::CommandResult lost3dsg(const std::string& args) {
  return testing::run_command(quoted(LOST3DSG_BINARY) + " " + args);
}

// `similarity ARGS --json`, which must succeed.
json similarity(const std::string& args) {
  testing::CommandResult result = lost3dsg("similarity " + args + " --json");
  EXPECT_EQ(result.status, 0) << result.err;
  return json::parse(result.out);
}

double component(const json& result, const std::string& name) {
  return result["components"][name]["similarity"].get<double>();
}

TEST(CmdSimilarity, MugIsNearerCupThanHammer) {
  const json cup = similarity("--label mug --label cup");
  const json hammer = similarity("--label mug --label hammer");
  EXPECT_GT(component(cup, "label"), component(hammer, "label"));
  EXPECT_GT(cup["total"].get<double>(), hammer["total"].get<double>());
  EXPECT_EQ(cup["components"]["label"]["weight"], 1.0) << "the only component takes all weight";
}

TEST(CmdSimilarity, CrimsonIsNearerRedThanBlue) {
  const json crimson = similarity("--colour red --colour crimson");
  const json blue = similarity("--color red --color blue");
  EXPECT_NEAR(component(crimson, "colour"), 0.836, 0.001);  // docs/similarity.md, RGB
  EXPECT_NEAR(component(blue, "colour"), 0.184, 0.001);
}

TEST(CmdSimilarity, UnknownAttributesAreMissingAndNeverAgree) {
  const json r = similarity(
      "--label mug --label hammer --colour unknown --colour unknown "
      "--material unknown --material ''");
  for (const char* name : {"colour", "material", "description"}) {
    EXPECT_EQ(r["components"][name]["state"], "missing") << name;
    EXPECT_TRUE(r["components"][name]["similarity"].is_null()) << name;
    EXPECT_EQ(r["components"][name]["weight"], 0.0) << name;
  }
  EXPECT_EQ(r["total"], r["components"]["label"]["similarity"])
      << "unknown colours and materials must not raise the total";
  EXPECT_LT(r["total"].get<double>(), 0.5);

  const json nothing = similarity(R"('{"label": "unknown", "color": "unknown"}' '{}')");
  EXPECT_TRUE(nothing["total"].is_null()) << "no evidence is neither 0 nor 1";
  const testing::CommandResult table = lost3dsg("similarity --label unknown --label unknown");
  EXPECT_EQ(table.status, 0) << table.err;
  EXPECT_THAT(table.out, HasSubstr("no evidence"));
}

TEST(CmdSimilarity, ThePaperProfileReproducesTheUnknownMatchesUnknownFlaw) {
  const std::string all_unknown =
      "--label unknown --label unknown --colour unknown --colour unknown "
      "--material unknown --material unknown";
  const json paper = similarity(all_unknown + " --profile paper");
  EXPECT_EQ(paper["profile"], "paper");
  EXPECT_NEAR(paper["total"].get<double>(), 0.60, 1e-9);  // 0.15 + 0.30 + 0.15, description 0
  EXPECT_TRUE(similarity(all_unknown)["total"].is_null());
}

TEST(CmdSimilarity, JsonAndPairFormsAgree) {
  const json from_json = similarity(
      R"('{"label": "mug", "colour": "red", "material": "ceramic", "description": "red ceramic coffee mug"}' )"
      R"('{"label": "cup", "color": "dark red", "material": "porcelain", "description": "crimson porcelain cup"}')");
  const json from_pairs = similarity(
      "--label mug --label cup --colour red --colour 'dark red' --material ceramic "
      "--material porcelain --description 'red ceramic coffee mug' "
      "--description 'crimson porcelain cup'");
  EXPECT_EQ(from_json, from_pairs);
  // The description goes through the sentence model (docs/embeddings.md: 0.673 for MiniLM).
  EXPECT_NEAR(component(from_json, "description"), 0.673, 0.02);
  double weights = 0;
  for (const auto& [name, part] : from_json["components"].items())
    weights += part["weight"].get<double>();
  EXPECT_NEAR(weights, 1.0, 1e-9) << "renormalised weights sum to 1";
  EXPECT_NEAR(from_json["components"]["description"]["weight"].get<double>(), 0.40, 1e-9);
}

TEST(CmdSimilarity, TheTableIsAligned) {
  const testing::CommandResult result =
      lost3dsg("similarity --label mug --label 'coffee cup' --colour red --colour blorfish");
  ASSERT_EQ(result.status, 0) << result.err;
  std::istringstream lines(result.out);
  std::vector<std::string> rows;
  for (std::string line; std::getline(lines, line);) rows.push_back(line);
  ASSERT_GE(rows.size(), 6u) << result.out;
  const std::size_t state_column = rows[0].find("state");
  ASSERT_NE(state_column, std::string::npos) << result.out;
  const char* states[] = {"present", "out_of_vocabulary", "missing", "missing"};
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(rows[i + 1].find(states[i]), state_column) << result.out;
  }
  EXPECT_EQ(rows[5].rfind("total", 0), 0u) << result.out;
}

TEST(CmdSimilarity, WeightsComeFromTheConfig) {
  TempDir dir;
  testing::write_file(dir / "config.json", R"({"weight_label": 0.0})");
  const json r = similarity("--label mug --label hammer --colour red --colour red --config " +
                            quoted(dir / "config.json"));
  EXPECT_EQ(r["components"]["label"]["weight"], 0.0);
  EXPECT_EQ(r["total"], 1.0) << "only the identical colours count";
}

TEST(CmdSimilarity, BadArgumentsAreNamed) {
  struct Case {
    std::string args;
    std::string message;
  };
  const Case cases[] = {
      {R"('{"label": mug}' '{}')", "argument A is not valid JSON"},
      {R"('{}' '[1, 2]')", "argument B must be a JSON object"},
      {R"('{"colr": "red"}' '{}')", "argument A: unknown key \"colr\""},
      {R"('{"label": 3}' '{}')", "argument A: \"label\" must be a string"},
      {R"('{}')", "give both A and B"},
      {"--label mug", "--label takes two values"},
      {"--label a --label b --label c", "--label takes two values"},
      {R"('{}' '{}' --label a --label b)", "not both"},
      {"", "nothing to compare"},
  };
  for (const Case& c : cases) {
    const testing::CommandResult result = lost3dsg("similarity " + c.args);
    EXPECT_EQ(result.status, 2) << c.args << ": " << result.err;
    EXPECT_THAT(result.err, HasSubstr(c.message)) << c.args;
  }
}

TEST(CmdSimilarity, ABadConfigValueNamesTheKey) {
  TempDir dir;
  testing::write_file(dir / "config.json",
                      R"({"embedding_url": "ftp://example.org", "embedding_model": "m"})");
  const testing::CommandResult result =
      lost3dsg("similarity --label a --label b --config " + quoted(dir / "config.json"));
  EXPECT_EQ(result.status, 1);
  EXPECT_THAT(result.err, HasSubstr("\"embedding_url\""));
  testing::write_file(dir / "config.json", R"({"embedding_url": "http://127.0.0.1:9"})");
  EXPECT_THAT(
      lost3dsg("similarity --label a --label b --config " + quoted(dir / "config.json")).err,
      HasSubstr("\"embedding_model\""));
}

}  // namespace
}  // namespace lost3dsg
