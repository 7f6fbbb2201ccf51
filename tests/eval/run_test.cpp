// Scoring one scenario through the library (eval/run.h): the stream is parsed and checked against
// the truth, the engine runs in a temporary or kept database, the footprint is optional, and the
// report prints as text and JSON. Uses the default models (data/, ./setup.sh).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "eval/format.h"
#include "eval/run.h"
#include "eval/scenario.h"
#include "eval/tally.h"
#include "eval/temp_dir.h"

namespace lost3dsg::sim {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;

Scenario level1() {
  ScenarioOptions options;
  options.level = 1;
  options.seed = 5;
  return generate_scenario(options);
}

TEST(ParseStream, CollectsTruthTagsAndViewsAndSkipsBlankLines) {
  const Scenario s = level1();
  std::vector<std::string> lines = s.lines;
  lines.insert(lines.begin() + 1, "  \t");
  const ParsedStream stream = parse_stream(lines, s.name, {}, s.truth);
  EXPECT_EQ(stream.lines.size(), s.lines.size());
  EXPECT_EQ(stream.views.size(), s.lines.size() - 1);  // every line but the map is a frame
  ASSERT_FALSE(stream.truths.empty());
  for (const auto& [key, id] : stream.truths) EXPECT_GE(s.truth.find(id), 0) << id;
}

TEST(ParseStream, RefusesAnUnknownTruthTagOrAnInvalidLineNamingIt) {
  const Scenario s = level1();
  std::vector<std::string> lines = s.lines;
  std::size_t at = 1, tag = std::string::npos;
  for (; at < lines.size() && tag == std::string::npos; ++at) tag = lines[at].find("\"truth\":\"");
  ASSERT_NE(tag, std::string::npos);
  lines[at - 1].insert(tag + 9, "ghost-");  // line `at`, counted from 1
  try {
    parse_stream(lines, "f.jsonl", {}, s.truth);
    FAIL() << "no error";
  } catch (const std::runtime_error& error) {
    EXPECT_THAT(error.what(), HasSubstr("f.jsonl: line " + std::to_string(at) + ": detections["));
    EXPECT_THAT(error.what(), HasSubstr("not an object of the truth file"));
  }
  lines = {"{\"type\": \"frame\", \"seq\": \"one\"}"};
  EXPECT_THROW(parse_stream(lines, "f.jsonl", {}, s.truth), std::runtime_error);
  EXPECT_THROW(read_stream("/nonexistent/frames.jsonl", s.truth), std::runtime_error);
}

// eval reads a stream within the input bounds of its --config, as ingest does.
TEST(ParseStream, AppliesTheConfiguredInputLimits) {
  const Scenario s = level1();
  EXPECT_NO_THROW(parse_stream(s.lines, s.name, {}, s.truth));
  InputLimits one_detection;
  one_detection.max_detections = 1;
  try {
    parse_stream(s.lines, "f.jsonl", {}, s.truth, one_detection);
    FAIL() << "no error";
  } catch (const std::runtime_error& error) {
    EXPECT_THAT(error.what(), HasSubstr("more than max_detections (1)"));
  }
}

TEST(ReadStream, ReadsAFramesFile) {
  const Scenario s = level1();
  const TempDir dir;
  write_scenario(s, dir.path());
  const ParsedStream stream = read_stream(dir.path() / "frames.jsonl", s.truth);
  EXPECT_EQ(stream.truths, parse_stream(s.lines, s.name, {}, s.truth).truths);
}

TEST(RunEngine, ScoresAScenarioWithAndWithoutAFootprint) {
  const Scenario s = level1();
  const ParsedStream stream = parse_stream(s.lines, s.name, {}, s.truth);
  const UpdateConfig config = UpdateConfig::builtin("default");
  RunSettings settings;
  const RunOutput plain = run_engine(stream, s.truth, config, settings);
  EXPECT_EQ(plain.frames, static_cast<std::int64_t>(s.lines.size()) - 1);
  EXPECT_EQ(plain.report.scenario, s.name);
  EXPECT_EQ(plain.report.detections.total, 3);
  EXPECT_FALSE(plain.footprint);

  settings.footprint = true;
  const RunOutput measured = run_engine(stream, s.truth, config, settings);
  ASSERT_TRUE(measured.footprint);
  EXPECT_GT(measured.footprint->nodes, 0);
  EXPECT_GT(measured.footprint->file_bytes, measured.footprint->empty_file_bytes);
  // The same run: the footprint changes nothing of the report.
  EXPECT_EQ(to_json(measured.report, s.truth), to_json(plain.report, s.truth));

  const json j = run_json(measured, s.truth, config);
  EXPECT_EQ(j["profile"], "default");
  EXPECT_EQ(j["frames"], measured.frames);
  EXPECT_TRUE(j["footprint"]["bytes_per_object"]["graph"].is_number());
  EXPECT_FALSE(run_json(plain, s.truth, config).contains("footprint"));

  std::ostringstream text;
  print_run(text, measured, "default");
  EXPECT_THAT(text.str(), HasSubstr("scenario level1-seed5  profile default  frames "));
  EXPECT_THAT(text.str(), HasSubstr("  detections          " + ratio(plain.report.detections)));
  EXPECT_THAT(text.str(), HasSubstr("bytes per object    graph "));
}

TEST(RunEngine, KeepsTheDatabaseOnlyWhenNew) {
  const Scenario s = level1();
  const ParsedStream stream = parse_stream(s.lines, s.name, {}, s.truth);
  const TempDir dir;
  RunSettings settings;
  settings.history_samples = 2;
  settings.keep_db = dir.path() / "kept.db";
  const RunOutput run = run_engine(stream, s.truth, UpdateConfig::builtin("paper"), settings);
  EXPECT_EQ(run.report.history.size(), 2u);
  EXPECT_TRUE(std::filesystem::exists(settings.keep_db));
  try {
    run_engine(stream, s.truth, UpdateConfig::builtin("paper"), settings);
    FAIL() << "no error";
  } catch (const std::runtime_error& error) {
    EXPECT_THAT(error.what(), HasSubstr("kept.db: exists; eval needs a fresh database"));
  }
}

TEST(Footprint, BytesPerObjectByPurpose) {
  Footprint f;
  f.nodes = 2;
  f.tables = {{"nodes", {100, 4096}},
              {"node_embeddings", {60, 4096}},
              {"embeddings", {40, 4096}},
              {"node_versions", {20, 4096}},
              {"sqlite_schema", {10, 4096}}};
  f.file_bytes = 9000;
  f.empty_file_bytes = 1000;
  const json j = footprint_json(f);
  EXPECT_EQ(j["bytes_per_object"]["graph"], 50.0);
  EXPECT_EQ(j["bytes_per_object"]["node_embeddings"], 30.0);
  EXPECT_EQ(j["bytes_per_object"]["embedding_cache"], 20.0);
  EXPECT_EQ(j["bytes_per_object"]["history"], 10.0);
  EXPECT_EQ(j["bytes_per_object"]["all"], 115.0);
  EXPECT_EQ(j["bytes_per_object"]["file_growth"], 4000.0);
  EXPECT_EQ(j["tables"]["nodes"]["pages"], 4096);
}

TEST(Format, RatesAndCells) {
  EXPECT_EQ(fixed(0.9565), "0.957");
  EXPECT_EQ(fixed(1234.56, 0), "1235");
  EXPECT_EQ(ratio({2, 3}), "2/3");
  EXPECT_EQ(rate({2, 3}), "0.667");
  EXPECT_EQ(rate({0, 0}), "-");
  EXPECT_EQ(cell({2, 3}), "2/3 (0.67)");
  EXPECT_EQ(cell({0, 0}), "-");
}

TEST(Tally, CountsAddUpAndScoresAverage) {
  RunOutput a, b;
  a.report.deletions = {1, 2};
  a.report.final.f1 = 0.5;
  a.seconds = 1;
  b.report.deletions = {2, 2};
  b.report.final.f1 = 1.0;
  b.report.false_deletions = 3;
  b.seconds = 2;
  Tally t;
  EXPECT_EQ(t.mean(1), 0);
  t.add(a, 3);
  t.add(b, 5);
  const json j = t.to_json();
  EXPECT_EQ(j["runs"], 2);
  EXPECT_EQ(j["objects"], 4.0);
  EXPECT_EQ(j["deletions"], json({{"hit", 3}, {"total", 4}}));
  EXPECT_EQ(j["false_deletions"], 3);
  EXPECT_EQ(j["final_f1"], 0.75);
  EXPECT_EQ(j["seconds"], 3.0);
}

}  // namespace
}  // namespace lost3dsg::sim
