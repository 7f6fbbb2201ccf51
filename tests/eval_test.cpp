// End to end: the metrics tell a perfect scene graph from a naive one, and `lost3dsg eval`
// scores a simulated scenario through the real ingest and scene update.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "eval/metrics.h"
#include "eval/scenario.h"
#include "tests/support/test_support.h"

namespace lost3dsg {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;
using testing::quoted;
using testing::run_command;
using testing::TempDir;

const std::string kBinary = LOST3DSG_BINARY;

testing::CommandResult lost3dsg(const std::string& args) {
  return run_command(quoted(kBinary) + " " + args);
}

struct Tagged {
  std::int64_t seq;
  int index;
  std::string truth;
  Box box;
};

// Every truth-tagged detection of a scenario, in stream order.
std::vector<Tagged> tagged_detections(const sim::Scenario& scenario, sim::DetectionTruths& tags,
                                      std::vector<std::int64_t>& seqs) {
  std::vector<Tagged> out;
  for (std::size_t i = 1; i < scenario.lines.size(); ++i) {
    const json frame = json::parse(scenario.lines[i]);
    const std::int64_t seq = frame["seq"];
    seqs.push_back(seq);
    for (std::size_t d = 0; d < frame["detections"].size(); ++d) {
      const json& det = frame["detections"][d];
      if (!det["truth"].is_string()) continue;
      Box box;
      for (int a = 0; a < 3; ++a) {
        box.min[a] = det["min"][a];
        box.max[a] = det["max"][a];
      }
      out.push_back({seq, static_cast<int>(d), det["truth"], box});
      tags[{seq, static_cast<int>(d)}] = det["truth"];
    }
  }
  return out;
}

// The scene graph an oracle would keep: one node per present, already detected object, at its
// true box, with every detection of it as provenance.
sim::RunRecord perfect_run(const sim::Scenario& scenario) {
  sim::RunRecord run;
  std::vector<std::int64_t> seqs;
  const std::vector<Tagged> detections = tagged_detections(scenario, run.detections, seqs);
  const sim::Truth& truth = scenario.truth;
  for (std::int64_t seq : seqs) {
    std::map<std::string, Box> present;
    for (const sim::TruthEvent& e : truth.events) {
      if (e.seq > seq) break;
      if (e.kind == sim::EventKind::kRemove) {
        present.erase(e.id);
      } else {
        present[e.id] = e.box;
      }
    }
    sim::SceneSnapshot scene;
    for (const auto& [id, box] : present) {
      sim::NodeSnapshot node;
      node.id = truth.find(id) + 1;
      node.support = truth.objects[truth.find(id)].support;
      node.box = box;
      for (const Tagged& d : detections)
        if (d.truth == id && d.seq <= seq) node.provenance.emplace_back(d.seq, d.index);
      if (!node.provenance.empty()) scene.nodes.push_back(node);
    }
    run.live[seq] = scene;
  }
  for (std::int64_t seq : sim::sample_seqs(seqs, 8)) run.history[seq] = run.live[seq];
  return run;
}

// The naive graph: a new node for every detection, never removed.
sim::RunRecord naive_run(const sim::Scenario& scenario) {
  sim::RunRecord run;
  std::vector<std::int64_t> seqs;
  const std::vector<Tagged> detections = tagged_detections(scenario, run.detections, seqs);
  sim::SceneSnapshot scene;
  std::size_t next = 0;
  for (std::int64_t seq : seqs) {
    for (; next < detections.size() && detections[next].seq == seq; ++next) {
      sim::NodeSnapshot node;
      node.id = static_cast<std::int64_t>(next) + 1;
      node.box = detections[next].box;
      node.provenance = {{seq, detections[next].index}};
      scene.nodes.push_back(node);
    }
    run.live[seq] = scene;
  }
  for (std::int64_t seq : sim::sample_seqs(seqs, 8)) run.history[seq] = run.live[seq];
  return run;
}

sim::Scenario scenario(int level, std::uint64_t seed) {
  sim::ScenarioOptions options;
  options.level = level;
  options.seed = seed;
  return sim::generate_scenario(options);
}

TEST(EvalMetrics, APerfectSceneGraphScoresOne) {
  for (int level = 1; level <= 3; ++level) {
    const sim::Scenario s = scenario(level, 21);
    const sim::Report r = sim::evaluate(s.truth, perfect_run(s));
    SCOPED_TRACE(s.name);
    EXPECT_GT(r.detections.total, 0);
    EXPECT_EQ(r.detections.hit, r.detections.total);
    EXPECT_GT(r.deletions.total + r.updates.total, 0);
    EXPECT_EQ(r.deletions.hit, r.deletions.total);
    EXPECT_EQ(r.updates.hit, r.updates.total);
    EXPECT_EQ(r.updates_same_id.hit, r.updates_same_id.total);
    EXPECT_DOUBLE_EQ(r.final.f1, 1.0);
    EXPECT_DOUBLE_EQ(r.history_f1, 1.0);
  }
}

TEST(EvalMetrics, ANaiveSceneGraphScoresLow) {
  for (int level = 1; level <= 3; ++level) {
    const sim::Scenario s = scenario(level, 21);
    const sim::Report r = sim::evaluate(s.truth, naive_run(s));
    SCOPED_TRACE(s.name);
    EXPECT_EQ(r.detections.hit, r.detections.total);  // it never misses an object...
    EXPECT_EQ(r.deletions.hit, 0);                    // ...but never forgets one,
    EXPECT_EQ(r.updates.hit, 0);                      // duplicates every moved one,
    EXPECT_LT(r.final.precision, 0.1);                // and is mostly duplicates.
    EXPECT_LT(r.final.f1, 0.2);
    EXPECT_LT(r.history_f1, 0.5);
  }
}

// Writes a level-1 scenario into `dir` through the CLI.
void simulate(const TempDir& dir, const std::string& extra = "") {
  auto sim = lost3dsg("sim --level 1 --seed 5 --out " + quoted(dir.path()) + " " + extra);
  ASSERT_EQ(sim.status, 0) << sim.err;
  EXPECT_THAT(sim.out, HasSubstr("level1-seed5"));
}

TEST(EvalCli, JsonReportOfALevelOneScenario) {
  TempDir dir;
  simulate(dir);
  auto eval = lost3dsg("eval --frames " + quoted(dir / "frames.jsonl") + " --truth " +
                       quoted(dir / "truth.json") + " --json");
  ASSERT_EQ(eval.status, 0) << eval.err;
  const json report = json::parse(eval.out);
  EXPECT_EQ(report["scenario"], "level1-seed5");
  EXPECT_EQ(report["profile"], "default");
  EXPECT_EQ(report["detections"]["total"], 3);
  for (const char* key : {"detections", "deletions", "updates", "updates_same_id"}) {
    EXPECT_TRUE(report[key]["hit"].is_number_integer()) << key;
    EXPECT_LE(report[key]["hit"].get<int>(), report[key]["total"].get<int>()) << key;
  }
  EXPECT_EQ(report["deletions"]["total"].get<int>() + report["updates"]["total"].get<int>() > 0,
            true);
  for (const char* key : {"tp", "fp", "fn", "precision", "recall", "f1"})
    EXPECT_TRUE(report["final"][key].is_number()) << key;
  EXPECT_TRUE(report["history"]["f1"].is_number());
  // The run left nothing beside the scenario.
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(dir.path()))
    ++files;
  EXPECT_EQ(files, 2u);
}

// #15: an RGB-D scenario goes through the whole perception path: its frames carry images and
// masks, not object boxes, every line is accepted, and the boxes made from the pixels lie near
// the true ones. The same seed writes the same files.
TEST(EvalCli, AnRgbdScenarioIsScoredThroughThePerceptionPath) {
  TempDir dir, again;
  simulate(dir, "--rgbd");
  simulate(again, "--rgbd");
  std::ifstream frames(dir / "frames.jsonl");
  std::string map_line, first;
  std::getline(frames, map_line);
  std::getline(frames, first);
  const json frame = json::parse(first);
  EXPECT_EQ(frame["images"]["depth"]["path"], "depth/000000.png");
  ASSERT_FALSE(frame["detections"].empty());
  for (const json& detection : frame["detections"]) {
    const bool surface = detection["layer"] == "support";
    EXPECT_EQ(detection.contains("min"), surface) << detection.dump();
    if (!surface) {
      EXPECT_TRUE(detection["mask"]["counts"].is_string()) << detection.dump();
    }
  }
  for (const char* file : {"frames.jsonl", "depth/000003.png", "rgb/000003.png"}) {
    std::ifstream x(dir / file, std::ios::binary), y(again / file, std::ios::binary);
    EXPECT_EQ(std::string(std::istreambuf_iterator<char>(x), {}),
              std::string(std::istreambuf_iterator<char>(y), {}))
        << file;
  }
  auto ingest =
      lost3dsg("ingest " + quoted(dir / "db.sqlite") + " " + quoted(dir / "frames.jsonl"));
  EXPECT_EQ(ingest.status, 0) << ingest.err;
  EXPECT_THAT(ingest.err, HasSubstr("0 rejected"));
  auto eval = lost3dsg("eval --frames " + quoted(dir / "frames.jsonl") + " --truth " +
                       quoted(dir / "truth.json") + " --json");
  ASSERT_EQ(eval.status, 0) << eval.err;
  const json report = json::parse(eval.out);
  EXPECT_GT(report["box_corner_error"]["detections"].get<int>(), 20);
  EXPECT_LT(report["box_corner_error"]["median"].get<double>(), 0.03);
  EXPECT_GT(report["colour_agreement"]["agrees"].get<int>(),
            0.8 * report["colour_agreement"]["coloured"].get<int>());
  EXPECT_GT(report["final"]["f1"].get<double>(), 0.9);
}

// #19: `bench` runs its three passes and reports them (figures are never asserted: CI only
// checks that it runs and says what it measured).
TEST(BenchCli, ThreePassesOfOneStreamAreReportedAsJsonAndForPeople) {
  TempDir dir;
  simulate(dir);
  auto bench =
      lost3dsg("bench --frames " + quoted(dir / "frames.jsonl") + " --json --repeat 2 --window 20");
  ASSERT_EQ(bench.status, 0) << bench.err;
  const json report = json::parse(bench.out);
  EXPECT_EQ(report["format"], "lost3dsg.bench/1");
  const int lines = report["lines"].get<int>();
  EXPECT_GT(lines, 10);
  EXPECT_EQ(report["uncached"]["frames"], lines) << "every line applied, once";
  // The replay's frames are new frames (seqs shifted), its map line the same map: unchanged.
  EXPECT_EQ(report["cached"]["frames"], 2 * lines - 1);
  int windowed = 0;
  for (const json& window : report["cached"]["windows"]) {
    EXPECT_LE(window["lines"].get<int>(), 20);
    windowed += window["lines"].get<int>();
  }
  EXPECT_EQ(windowed, 2 * lines) << "the windows cover every line once";
  for (const char* pass : {"uncached", "cached"}) {
    EXPECT_GT(report[pass]["frames_per_second"].get<double>(), 0) << pass;
    EXPECT_LE(report[pass]["latency_ms"]["p50"].get<double>(),
              report[pass]["latency_ms"]["p99"].get<double>())
        << pass;
  }
  EXPECT_EQ(report["baseline"]["frames"], 2 * lines);
  EXPECT_GE(report["rows_per_frame"].get<double>(), 1.0);
  EXPECT_GT(report["cached_over_baseline"].get<double>(), 0);
  EXPECT_GT(report["table_bytes"]["observations"].get<int>(), 0);
  EXPECT_GT(report["peak_rss_kb"].get<int>(), 0);
  // Its databases were temporary: nothing is left beside the scenario.
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(dir.path()))
    ++files;
  EXPECT_EQ(files, 2u);

  auto text = lost3dsg("bench --level 1 --seed 2");
  ASSERT_EQ(text.status, 0) << text.err;
  EXPECT_THAT(text.out, HasSubstr("cached / baseline:"));
  EXPECT_THAT(text.out, HasSubstr("level1-seed2"));
  EXPECT_NE(lost3dsg("bench --frames " + quoted(dir / "frames.jsonl") + " --level 2").status, 0)
      << "a file or a level, not both";
}

TEST(EvalCli, ThePaperProfileRunsAndPrintsATable) {
  TempDir dir;
  simulate(dir, "--noise low");
  auto eval = lost3dsg("eval --frames " + quoted(dir / "frames.jsonl") + " --truth " +
                       quoted(dir / "truth.json") + " --profile paper --footprint");
  ASSERT_EQ(eval.status, 0) << eval.err;
  EXPECT_THAT(eval.out, HasSubstr("profile paper"));
  EXPECT_THAT(eval.out, HasSubstr("deletions"));
  EXPECT_THAT(eval.out, HasSubstr("bytes per object"));
}

// #17: the plots are drawn by lost3dsg-images (lost3dsg loads no OpenCV), one per sweep.
TEST(EvalCli, TheNoiseSuitesPlotsAreDrawn) {
  TempDir dir;
  auto eval = lost3dsg("eval --suite noise --seeds 1 --levels 1 --profiles default --plots " +
                       quoted(dir / "plots"));
  ASSERT_EQ(eval.status, 0) << eval.err;
  for (const char* sweep : {"miss-rate", "paraphrase-rate", "unknown-rate"}) {
    const std::filesystem::path png = dir / "plots" / ("noise-" + std::string(sweep) + ".png");
    EXPECT_GT(std::filesystem::exists(png) ? std::filesystem::file_size(png) : 0, 10000u) << png;
    EXPECT_THAT(eval.out, HasSubstr("](noise-" + std::string(sweep) + ".png)"));
  }
}

TEST(EvalCli, RefusesMalformedTruthNamingLineFieldAndValue) {
  TempDir dir;
  simulate(dir);
  std::string truth = testing::read_file(dir / "truth.json");
  const std::size_t at = truth.find("\"kind\":\"move\"");
  ASSERT_NE(at, std::string::npos);
  truth.replace(at, 13, "\"kind\":\"jump\"");
  testing::write_file(dir / "truth.json", truth);
  auto eval = lost3dsg("eval --frames " + quoted(dir / "frames.jsonl") + " --truth " +
                       quoted(dir / "truth.json"));
  EXPECT_EQ(eval.status, 1);
  const int line = 1 + static_cast<int>(std::count(truth.begin(), truth.begin() + at, '\n'));
  EXPECT_THAT(eval.err, HasSubstr("truth.json:" + std::to_string(line) + ": events["));
  EXPECT_THAT(eval.err,
              HasSubstr("].kind: expected \"place\", \"move\" or \"remove\", got \"jump\""));
}

TEST(EvalCli, RefusesMalformedFramesNamingTheLine) {
  TempDir dir;
  simulate(dir);
  std::string frames = testing::read_file(dir / "frames.jsonl");
  // Line 3 (the second frame): an unknown truth id.
  std::size_t line3 = frames.find('\n', frames.find('\n') + 1) + 1;
  const std::size_t tag = frames.find("\"truth\":\"", line3);
  ASSERT_LT(tag, frames.find('\n', line3));
  frames.insert(tag + 9, "ghost-");
  testing::write_file(dir / "frames.jsonl", frames);
  auto eval = lost3dsg("eval --frames " + quoted(dir / "frames.jsonl") + " --truth " +
                       quoted(dir / "truth.json"));
  EXPECT_EQ(eval.status, 1);
  EXPECT_THAT(eval.err, HasSubstr("line 3: detections["));
  EXPECT_THAT(eval.err, HasSubstr("ghost-"));

  testing::write_file(dir / "frames.jsonl", "{\"type\": \"frame\", \"seq\": \"one\"}\n");
  eval = lost3dsg("eval --frames " + quoted(dir / "frames.jsonl") + " --truth " +
                  quoted(dir / "truth.json"));
  EXPECT_EQ(eval.status, 1);
  EXPECT_THAT(eval.err, HasSubstr("line 1"));
  EXPECT_THAT(eval.err, HasSubstr("seq"));
}

TEST(EvalCli, UsageErrorsExitTwo) {
  EXPECT_EQ(lost3dsg("sim --level 5 --seed 1 --out /tmp/x").status, 2);
  EXPECT_EQ(lost3dsg("eval --frames /nonexistent --truth /nonexistent").status, 2);
  // A suite compares built-in profiles: thresholds it would ignore are refused in words.
  const auto with_config = lost3dsg("eval --suite noise --config /dev/null");
  EXPECT_EQ(with_config.status, 2);
  EXPECT_THAT(with_config.err, ::testing::HasSubstr("--config"));
  EXPECT_EQ(lost3dsg("eval --suite paper --profile paper").status, 2);
}

}  // namespace
}  // namespace lost3dsg
