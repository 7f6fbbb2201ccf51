// The question corpus (tests/questions/, issue #17): questions as operators ask them, with the
// answer the simulator's truth gives, asked of the scene the real scene update builds from the
// simulated stream. Each scene is generated again (the simulator is deterministic) and checked
// against its committed truth first, so that a changed simulator fails here, naming the file to
// regenerate (tests/questions/generate.py), rather than scoring questions about another world.
// A node's truth is the most frequent truth tag of the detections it was given (as eval's
// metrics read it). The report prints right answers per form, with the semantic scorer
// (skipped without the offline models). Issue #17's targets are 95 % over all and 90 % on every
// form; not met yet (94.9 % over all; where is with a detail 88.5 %, hand-written synonyms
// 84.8 %), the test holds what is reached (kOverall, kPerForm) so that no change loses
// ground, and is to be raised to the targets as they are met.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "engine/store/scene_reader.h"
#include "engine/tracking/update_config.h"
#include "eval/run.h"
#include "eval/scenario.h"
#include "query/executor.h"
#include "query/semantic_scorer.h"
#include "tests/support/test_support.h"

namespace lost3dsg {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

const fs::path kCorpus = fs::path(LOST3DSG_SOURCE_DIR) / "tests" / "questions";
//! Issue #17's targets: right answers over all and on every form.
constexpr double kOverall = 0.95;
constexpr double kPerForm = 0.90;

std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

//! One simulated scene, ingested, with the truth of every node.
struct Scene {
  std::unique_ptr<Store> store;
  std::map<std::int64_t, std::string> truth_of;  //!< node id -> truth id
};

//! Generates "levelL-seedS", checks it against its committed truth, and ingests it into `db`.
Scene build_scene(const std::string& name, const fs::path& db) {
  int level = 0;
  unsigned long long seed = 0;
  if (std::sscanf(name.c_str(), "level%d-seed%llu", &level, &seed) != 2)
    throw std::runtime_error("scene name " + name + " is not levelL-seedS");
  sim::ScenarioOptions options;
  options.level = level;
  options.seed = seed;
  const sim::Scenario scenario = sim::generate_scenario(options);
  const fs::path committed = kCorpus / "scenes" / (name + ".truth.json");
  if (sim::format_truth(scenario.truth) != read_text(committed))
    throw std::runtime_error(committed.string() +
                             " differs from what the simulator generates now: regenerate the "
                             "corpus (tests/questions/generate.py)");
  const sim::ParsedStream stream = sim::parse_stream(scenario.lines, name, ".", scenario.truth);
  sim::RunSettings settings;
  settings.history_samples = 0;
  settings.keep_db = db;
  sim::run_engine(stream, scenario.truth, UpdateConfig::builtin("default"), settings);
  Scene scene;
  scene.store = std::make_unique<Store>(Store::open(db, OpenMode::kReadOnly));
  std::map<std::int64_t, std::map<std::string, int>> votes;
  const SceneReader reader(*scene.store);
  for (const Sighting& s : reader.sightings_until(scene.store->head_revision())) {
    auto tag = stream.truths.find({s.seq, static_cast<int>(s.det_index)});
    if (tag != stream.truths.end()) ++votes[s.node_id][tag->second];
  }
  for (const auto& [node, tally] : votes)
    scene.truth_of[node] =
        std::max_element(tally.begin(), tally.end(), [](const auto& a, const auto& b) {
          return a.second < b.second;
        })->first;
  return scene;
}

//! Right and asked, per form.
struct Tally {
  int right = 0, asked = 0;
};

class QuestionCorpus : public ::testing::Test {
 protected:
  void SetUp() override {
    try {
      scorer_ = std::make_unique<query::SemanticScorer>(SimilarityModels::load_default());
    } catch (const std::exception& error) {
      GTEST_SKIP() << "models not installed: " << error.what();
    }
  }

  Scene& scene(const std::string& name) {
    auto it = scenes_.find(name);
    if (it == scenes_.end()) it = scenes_.emplace(name, build_scene(name, dir_ / name)).first;
    return it->second;
  }

  //! The truths of `ids` in `scene` ("?" for a node no truth-tagged detection made).
  static std::multiset<std::string> truths(const Scene& scene,
                                           const std::vector<std::int64_t>& ids) {
    std::multiset<std::string> out;
    for (std::int64_t id : ids) {
      auto it = scene.truth_of.find(id);
      out.insert(it == scene.truth_of.end() ? "?" : it->second);
    }
    return out;
  }

  //! Whether `answer` gives what `expect` says, with what it gave instead in `got`.
  static bool judge(const Scene& scene, const query::Answer& answer, const json& expect,
                    std::string& got) {
    std::vector<std::int64_t> ids;
    std::string state;
    for (const query::NodeHit& hit : answer.results) ids.push_back(hit.id);
    for (const query::NodeHistory& history : answer.histories) ids.push_back(history.node.id);
    if (!answer.results.empty()) state = answer.results.front().state;
    if (!answer.histories.empty()) state = answer.histories.front().node.state;
    if (expect.contains("yes")) {
      got = answer.yes ? (*answer.yes ? "yes" : "no") : "no yes/no";
      return answer.yes == expect["yes"].get<bool>();
    }
    if (expect.contains("count")) {
      got = answer.count ? std::to_string(*answer.count) : "no count";
      return answer.count == expect["count"].get<std::int64_t>();
    }
    const std::multiset<std::string> given = truths(scene, ids);
    got.clear();
    for (const std::string& truth : given) got += truth + " ";
    if (expect.contains("set")) {
      const std::multiset<std::string> wanted(expect["set"].begin(), expect["set"].end());
      return given == wanted;
    }
    if (ids.empty()) return false;
    const std::string first = *truths(scene, {ids.front()}).begin();
    got = first + " (" + state + ")";
    const bool top = first == expect["top"].get<std::string>();
    return top && (!expect.contains("state") || state == expect["state"].get<std::string>());
  }

  testing::TempDir dir_;
  std::unique_ptr<query::SemanticScorer> scorer_;
  std::map<std::string, Scene> scenes_;
};

TEST_F(QuestionCorpus, TopAnswersMeetTheTargetsOnEveryForm) {
  std::map<std::string, Tally> forms;
  Tally all;
  std::string failures;
  for (const char* file : {"generated.jsonl", "handwritten.jsonl"}) {
    std::ifstream in(kCorpus / file);
    ASSERT_TRUE(in) << file;
    std::string line;
    while (std::getline(in, line)) {
      if (line.empty()) continue;
      const json question = json::parse(line);
      Scene& s = scene(question["scene"]);
      query::QueryEngine engine(*s.store, *scorer_);
      const std::string text = question["q"];
      std::string got;
      bool right = false;
      try {
        right = judge(s, engine.ask(text), question["expect"], got);
      } catch (const std::exception& error) {
        got = std::string("error: ") + error.what();
      }
      Tally& form = forms[question["form"].get<std::string>()];
      ++form.asked, ++all.asked;
      if (right) {
        ++form.right, ++all.right;
      } else {
        failures += "  " + question["scene"].get<std::string>() + ": " + text + " -> " + got +
                    "; expected " + question["expect"].dump() + "\n";
      }
    }
  }
  const auto share = [](const Tally& t) { return t.asked == 0 ? 0.0 : 1.0 * t.right / t.asked; };
  std::printf("%-24s %6s %6s %7s\n", "form", "right", "asked", "top-1");
  for (const auto& [name, tally] : forms)
    std::printf("%-24s %6d %6d %6.1f%%\n", name.c_str(), tally.right, tally.asked,
                100 * share(tally));
  std::printf("%-24s %6d %6d %6.1f%%\n", "all", all.right, all.asked, 100 * share(all));
  std::printf("wrong answers:\n%s", failures.c_str());
  EXPECT_GE(all.asked, 400);
  EXPECT_GE(share(all), kOverall);
  for (const auto& [name, tally] : forms) EXPECT_GE(share(tally), kPerForm) << name;
}

}  // namespace
}  // namespace lost3dsg
