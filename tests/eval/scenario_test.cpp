// The simulator is deterministic, its worlds and paths do not depend on the noise, and its
// frames follow docs/ingest-format.md.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <tuple>
#include <vector>

#include "eval/scenario.h"

namespace lost3dsg::sim {
namespace {

using nlohmann::json;

ScenarioOptions options(int level, std::uint64_t seed) {
  ScenarioOptions o;
  o.level = level;
  o.seed = seed;
  return o;
}

TEST(Scenario, SameOptionsGiveIdenticalFiles) {
  for (int level = 1; level <= 3; ++level) {
    const Scenario a = generate_scenario(options(level, 11));
    const Scenario b = generate_scenario(options(level, 11));
    EXPECT_EQ(a.lines, b.lines) << "level " << level;
    EXPECT_EQ(format_truth(a.truth), format_truth(b.truth)) << "level " << level;
  }
}

TEST(Scenario, SeedsGiveDifferentWorlds) {
  EXPECT_NE(format_truth(generate_scenario(options(2, 1)).truth),
            format_truth(generate_scenario(options(2, 2)).truth));
}

TEST(Scenario, NoiseChangesDetectionsButNotTheWorldOrThePath) {
  ScenarioOptions quiet = options(3, 5), loud = options(3, 5);
  quiet.noise = *noise_preset("none");
  loud.noise = *noise_preset("high");
  loud.noise.min_visible = quiet.noise.min_visible;
  const Scenario a = generate_scenario(quiet), b = generate_scenario(loud);
  ASSERT_EQ(a.lines.size(), b.lines.size());
  ASSERT_EQ(a.truth.events.size(), b.truth.events.size());
  for (std::size_t i = 0; i < a.truth.events.size(); ++i) {
    EXPECT_EQ(a.truth.events[i].seq, b.truth.events[i].seq);
    EXPECT_EQ(a.truth.events[i].box, b.truth.events[i].box);
    EXPECT_EQ(a.truth.events[i].in_view_seqs, b.truth.events[i].in_view_seqs);
  }
  for (std::size_t i = 1; i < a.lines.size(); ++i)
    EXPECT_EQ(json::parse(a.lines[i])["camera"], json::parse(b.lines[i])["camera"]);
  EXPECT_NE(a.lines, b.lines);
}

TEST(Scenario, LevelsHaveThePaperSizes) {
  struct Expect {
    int level;
    int objects_min, objects_max, moves_min, removes;
  };
  for (const Expect& e :
       {Expect{1, 3, 3, 3, 3}, Expect{2, 21, 23, 2, 3}, Expect{3, 9, 11, 12, 3}}) {
    const Scenario s = generate_scenario(options(e.level, 3));
    int objects = 0, moves = 0, removes = 0;
    for (const TruthObject& o : s.truth.objects) objects += !o.support;
    for (const TruthEvent& ev : s.truth.events) {
      moves += ev.kind == EventKind::kMove;
      removes += ev.kind == EventKind::kRemove;
    }
    EXPECT_GE(objects, e.objects_min) << "level " << e.level;
    EXPECT_LE(objects, e.objects_max) << "level " << e.level;
    EXPECT_GE(moves, e.moves_min) << "level " << e.level;
    EXPECT_EQ(removes, e.removes) << "level " << e.level;
  }
}

// Objects placed at the start on each surface: resting on its top, centred over it.
std::map<std::string, int> objects_per_surface(const Truth& truth) {
  std::map<std::string, Box> tops;
  for (const TruthEvent& e : truth.events)
    if (e.seq == 0 && truth.objects[truth.find(e.id)].support) tops[e.id] = e.box;
  std::map<std::string, int> out;
  for (const TruthEvent& e : truth.events) {
    if (e.seq != 0 || truth.objects[truth.find(e.id)].support) continue;
    const Eigen::Vector3d centre = e.box.center();
    for (const auto& [id, top] : tops)
      if (e.box.min.z() == top.max.z() && centre.x() > top.min.x() && centre.x() < top.max.x() &&
          centre.y() > top.min.y() && centre.y() < top.max.y())
        ++out[id];
  }
  return out;
}

// Look-alike groups: objects of the same label, colour and material, by their descriptions.
std::vector<std::set<std::string>> look_alike_groups(const Truth& truth) {
  std::map<std::tuple<std::string, std::string, std::string>, std::set<std::string>> groups;
  for (const TruthObject& o : truth.objects)
    if (!o.support) groups[{o.label, o.color, o.material}].insert(o.description);
  std::vector<std::set<std::string>> out;
  for (auto& [look, descriptions] : groups)
    if (descriptions.size() > 1) out.push_back(std::move(descriptions));
  return out;
}

// The longest run of frames, over the rooms, between two frames taken from inside a room.
std::int64_t longest_absence(const Scenario& s) {
  const json rooms = json::parse(s.lines.front())["rooms"];
  std::vector<std::int64_t> last(rooms.size(), -1);
  std::int64_t longest = 0;
  for (std::size_t i = 1; i < s.lines.size(); ++i) {
    const json frame = json::parse(s.lines[i]);
    const json& p = frame["camera"]["position"];
    for (std::size_t r = 0; r < rooms.size(); ++r) {
      const json& box = rooms[r];
      if (p[0] < box["min"][0] || p[0] > box["max"][0] || p[1] < box["min"][1] ||
          p[1] > box["max"][1])
        continue;
      const std::int64_t seq = frame["seq"];
      if (last[r] >= 0) longest = std::max(longest, seq - last[r]);
      last[r] = seq;
      break;
    }
  }
  return longest;
}

// One test, as a level-4 generation takes seconds: the same seed gives the same bytes, and the
// world keeps the promises of docs/evaluation.md.
TEST(Scenario, Level4IsALargeFloorAndALongDayDeterministicPerSeed) {
  const Scenario s = generate_scenario(options(4, 2));
  const Scenario again = generate_scenario(options(4, 2));
  EXPECT_EQ(again.lines, s.lines);
  EXPECT_EQ(format_truth(again.truth), format_truth(s.truth));

  EXPECT_GE(json::parse(s.lines.front())["rooms"].size(), 10u);
  int objects = 0;
  for (const TruthObject& o : s.truth.objects) objects += !o.support;
  EXPECT_GE(objects, 200);
  EXPECT_GE(s.lines.size() - 1, 2000u);
  std::set<EventKind> later;
  for (const TruthEvent& e : s.truth.events)
    if (e.seq > 0) later.insert(e.kind);
  EXPECT_EQ(later.size(), 3u) << "places, moves and removals during the day";

  int most = 0;
  for (const auto& [id, count] : objects_per_surface(s.truth)) most = std::max(most, count);
  EXPECT_GE(most, 10) << "a crowded surface";
  int groups_of_3_to_5 = 0;
  for (const auto& group : look_alike_groups(s.truth))
    groups_of_3_to_5 += group.size() >= 3 && group.size() <= 5;
  EXPECT_GE(groups_of_3_to_5, 3);
  EXPECT_GE(longest_absence(s), 300) << "a room revisited hundreds of frames later";
}

TEST(Scenario, FramesFollowTheStreamFormat) {
  ScenarioOptions o = options(2, 4);
  o.noise.false_rate = 0.5;
  const Scenario s = generate_scenario(o);
  const json map = json::parse(s.lines.front());
  EXPECT_EQ(map["type"], "map");
  EXPECT_FALSE(map["rooms"].empty());
  std::set<std::string> ids;
  for (const TruthObject& object : s.truth.objects) ids.insert(object.id);
  std::int64_t last_seq = -1;
  int false_detections = 0, tracking_frames = 0;
  for (std::size_t i = 1; i < s.lines.size(); ++i) {
    const json frame = json::parse(s.lines[i]);
    ASSERT_EQ(frame["type"], "frame");
    EXPECT_GT(frame["seq"].get<std::int64_t>(), last_seq);
    last_seq = frame["seq"];
    tracking_frames += frame["mode"] == "tracking";
    const json& q = frame["camera"]["orientation"];
    const double norm = std::sqrt(
        q[0].get<double>() * q[0].get<double>() + q[1].get<double>() * q[1].get<double>() +
        q[2].get<double>() * q[2].get<double>() + q[3].get<double>() * q[3].get<double>());
    EXPECT_NEAR(norm, 1.0, 1e-6);
    EXPECT_EQ(frame["depth"]["data"].size(), 32u * 24u);
    for (const json& d : frame["detections"]) {
      EXPECT_FALSE(d["label"].get<std::string>().empty());
      for (int a = 0; a < 3; ++a) EXPECT_GE(d["max"][a].get<double>(), d["min"][a].get<double>());
      if (d["truth"].is_null()) {
        ++false_detections;
      } else {
        EXPECT_TRUE(ids.count(d["truth"].get<std::string>())) << d["truth"];
      }
    }
  }
  EXPECT_GT(false_detections, 0);
  EXPECT_GT(tracking_frames, 0);
  EXPECT_LT(tracking_frames, static_cast<int>(s.lines.size()) - 1);
}

TEST(Scenario, WordingVariesLikeAVisionLanguageModel) {
  ScenarioOptions o = options(2, 9);
  o.noise.wording.synonym_rate = 1.0;
  o.noise.wording.paraphrase_rate = 1.0;
  const Scenario s = generate_scenario(o);
  std::map<std::string, std::set<std::string>> labels, descriptions;
  for (std::size_t i = 1; i < s.lines.size(); ++i) {
    const json frame = json::parse(s.lines[i]);
    for (const json& d : frame["detections"])
      if (d["truth"].is_string()) {
        const std::string id = d["truth"].get<std::string>();
        labels[id].insert(d["label"].get<std::string>());
        descriptions[id].insert(d["description"].get<std::string>());
      }
  }
  int varied = 0;
  for (const auto& [id, words] : descriptions) varied += words.size() > 2;
  EXPECT_GT(varied, 10);
  for (const TruthObject& object : s.truth.objects) {
    if (labels.count(object.id)) {
      EXPECT_FALSE(labels[object.id].count(object.label)) << object.id;
    }
  }
}

TEST(Scenario, EveryEventOfTheRunIsSeenAfterwardsMostly) {
  // The final tour revisits every surface: nearly every change is observable.
  int events = 0, seen = 0;
  for (std::uint64_t seed = 1; seed <= 3; ++seed)
    for (int level = 1; level <= 3; ++level)
      for (const TruthEvent& e : generate_scenario(options(level, seed)).truth.events) {
        if (e.kind == EventKind::kPlace) continue;
        ++events;
        seen += !e.in_view_seqs->empty();
      }
  EXPECT_GE(seen, events * 8 / 10) << seen << " of " << events;
}

TEST(Scenario, RejectsBadOptions) {
  EXPECT_THROW(generate_scenario(options(5, 1)), std::invalid_argument);
  ScenarioOptions o = options(1, 1);
  o.noise.miss_rate = 1.5;
  EXPECT_THROW(generate_scenario(o), std::invalid_argument);
}

}  // namespace
}  // namespace lost3dsg::sim
