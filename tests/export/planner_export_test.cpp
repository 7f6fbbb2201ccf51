// The planner export (engine/export/planner_export.h) on a two-room scene written through
// RevisionWriter: its JSON against docs/planner.schema.json, its rows, the budget, the focus,
// --expand, --collapse and --since.
#include "engine/export/planner_export.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sstream>

#include "engine/export/tokens.h"
#include "tests/support/json_schema.h"
#include "tests/support/test_support.h"
#include "tests/support/two_room_scene.h"

namespace lost3dsg {
namespace {

using nlohmann::json;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

testing::SchemaValidator schema() {
  return testing::SchemaValidator(json::parse(
      testing::read_file(std::string(LOST3DSG_SOURCE_DIR) + "/docs/planner.schema.json")));
}

class PlannerScene : public testing::TwoRoomScene {
 protected:
  json planner(PlannerOptions options = {}) {
    if (options.revision == 0) options.revision = store_->head_revision();
    return export_planner(*store_, options);
  }

  static const json& room_named(const json& doc, const std::string& name) {
    for (const json& room : doc["rooms"])
      if (room["name"] == name) return room;
    throw std::runtime_error("no room " + name + " in " + doc.dump());
  }
};

TEST_F(PlannerScene, TheExportValidatesAgainstTheSchemaFile) {
  const testing::SchemaValidator validator = schema();
  PlannerOptions budget;
  budget.max_tokens = planner()["tokens"].get<std::int64_t>() - 1;
  budget.focus = {mug_.id};
  budget.focus_phrase = "the mug";
  PlannerOptions since;
  since.since = 2;
  PlannerOptions collapsed;
  collapsed.collapse = true;
  for (const PlannerOptions& options : {PlannerOptions{}, budget, since, collapsed}) {
    const json doc = planner(options);
    EXPECT_THAT(validator.errors(doc), ElementsAre()) << doc.dump();
  }
  PlannerOptions folded;
  folded.max_tokens = 320;
  const json doc = planner(folded);
  ASSERT_TRUE(doc.contains("folded"));
  EXPECT_THAT(validator.errors(doc), ElementsAre()) << doc.dump();
}

TEST_F(PlannerScene, TheValidatorCatchesWhatTheSchemaForbids) {
  const testing::SchemaValidator validator = schema();
  json doc = planner();
  ASSERT_TRUE(validator.errors(doc).empty());
  doc["rooms"][0]["view"] = "everything";
  doc["unplaced"]["objects"][0][5] = {1.5, 2, 3};
  doc.erase("tokens");
  EXPECT_THAT(validator.errors(doc),
              ElementsAre(HasSubstr("$: member \"tokens\" missing"),
                          HasSubstr("$.rooms[0].view: \"everything\" is none of"),
                          HasSubstr("$.unplaced.objects[0][5][0]: 1.5 is not of type")));
}

TEST_F(PlannerScene, ObjectsAreRowsUnderTheirSurfaceAndRoomInCentimetres) {
  const json doc = planner();
  EXPECT_EQ(doc["format"], "lost3dsg.planner/1");
  EXPECT_EQ(doc["revision"], 4);
  EXPECT_EQ(doc["seq"], 3);
  EXPECT_EQ(doc["now"], 1030.0) << "seconds ago count from the last frame";
  const json& office = room_named(doc, "office");
  EXPECT_EQ(office["view"], "full");
  ASSERT_EQ(office["surfaces"].size(), 1u);
  const json& desk = office["surfaces"][0];
  EXPECT_EQ(desk["label"], "desk");
  EXPECT_EQ(desk["centre_cm"], json({675, 140, 35}));
  EXPECT_EQ(desk["size_cm"], json({150, 80, 70}));
  ASSERT_EQ(desk["objects"].size(), 3u) << "book, mug (moved here), lamp";
  EXPECT_EQ(desk["objects"][0], json({mug_.id,
                                      "mug",
                                      "red",
                                      "ceramic",
                                      "with a chipped rim",
                                      {685, 135, 75},
                                      {10, 10, 10},
                                      "persistent",
                                      10,
                                      2}))
      << "seen at seq 2, 10 s before the last frame";
  EXPECT_EQ(desk["objects"][1][2], "green") << "the book";
  EXPECT_FALSE(desk.contains("name")) << "its name says no more than its label";
  const json& kitchen = room_named(doc, "kitchen");
  EXPECT_EQ(kitchen["surfaces"][0]["objects"].size(), 0u) << "the plate was removed";
  ASSERT_EQ(kitchen["objects"].size(), 1u);
  EXPECT_EQ(kitchen["objects"][0][1], "box");
  ASSERT_EQ(doc["unplaced"]["objects"].size(), 1u);
  EXPECT_EQ(doc["unplaced"]["objects"][0][7], "uncertain") << "the ball";
  EXPECT_EQ(doc["tokens"], estimate_tokens(doc.dump()));
}

TEST_F(PlannerScene, NowGivenCountsSecondsAgoFromIt) {
  PlannerOptions options;
  options.now = 1100;
  const json doc = planner(options);
  EXPECT_EQ(room_named(doc, "office")["surfaces"][0]["objects"][2][8], 70) << "the lamp";
}

TEST_F(PlannerScene, TheSameDatabaseExportsTheSameText) {
  PlannerOptions options;
  options.max_tokens = 400;
  EXPECT_EQ(planner(options).dump(), planner(options).dump());
}

TEST_F(PlannerScene, ABudgetCollapsesTheLeastRecentlySeenRoomFirstAndSaysSo) {
  const std::size_t full = planner()["tokens"];
  PlannerOptions options;
  options.max_tokens = static_cast<std::int64_t>(full) - 1;
  json doc = planner(options);
  EXPECT_LE(doc["tokens"].get<std::int64_t>(), *options.max_tokens);
  EXPECT_EQ(doc["tokens"], estimate_tokens(doc.dump()));
  EXPECT_EQ(doc["max_tokens"], *options.max_tokens);
  const json& kitchen = room_named(doc, "kitchen");
  EXPECT_EQ(kitchen["view"], "counts") << "last seen at seq 1; the office at seq 3";
  EXPECT_EQ(kitchen["counts"], json({{"objects", {{"box", 1}}}, {"surfaces", {{"table", 1}}}}));
  EXPECT_EQ(room_named(doc, "office")["view"], "full");
  EXPECT_FALSE(doc.contains("folded"));
  options.max_tokens = 320;
  doc = planner(options);
  EXPECT_LE(doc["tokens"].get<std::int64_t>(), 320);
  EXPECT_EQ(doc["tokens"], estimate_tokens(doc.dump()));
  ASSERT_EQ(doc["rooms"].size(), 1u);
  EXPECT_EQ(doc["rooms"][0]["name"], "office");
  EXPECT_EQ(doc["folded"]["rooms"], json::array({json::array({kitchen_.id, "kitchen", 1, 1})}));
}

TEST_F(PlannerScene, TheFocusKeepsItsSurfaceAndRoomWhateverTheBudget) {
  PlannerOptions options;
  options.focus = {box_.id};
  options.focus_phrase = "the box";
  options.max_tokens = 460;
  const json doc = planner(options);
  EXPECT_LE(doc["tokens"].get<std::int64_t>(), 460);
  EXPECT_EQ(doc["focus"], json({{"ids", {box_.id}}, {"phrase", "the box"}}));
  const json& kitchen = room_named(doc, "kitchen");
  EXPECT_EQ(kitchen["view"], "focus");
  ASSERT_EQ(kitchen["objects"].size(), 1u);
  EXPECT_EQ(kitchen["objects"][0][0], box_.id);
  EXPECT_EQ(kitchen["counts"]["surfaces"], json({{"table", 1}}));
  EXPECT_NE(room_named(doc, "office")["view"], "full");
  options.max_tokens = 20;
  EXPECT_THROW(
      {
        try {
          planner(options);
        } catch (const ExportError& error) {
          EXPECT_THAT(error.what(), HasSubstr("--max-tokens 20 is too small"));
          throw;
        }
      },
      ExportError);
}

TEST_F(PlannerScene, ExpandAndCollapseChooseTheViews) {
  PlannerOptions options;
  options.collapse = true;
  options.expand = {"kitchen"};
  const json doc = planner(options);
  EXPECT_EQ(room_named(doc, "kitchen")["view"], "full");
  EXPECT_EQ(room_named(doc, "office")["view"], "counts");
  EXPECT_EQ(room_named(doc, "office")["counts"]["objects"],
            json({{"book", 1}, {"lamp", 1}, {"mug", 1}}));
  options.expand = {"attic"};
  try {
    planner(options);
    ADD_FAILURE() << "an unknown room was expanded";
  } catch (const ExportError& error) {
    EXPECT_THAT(error.what(), HasSubstr("--expand: no room \"attic\" at revision 4"));
    EXPECT_THAT(error.what(), HasSubstr("rooms: kitchen, office"));
  }
}

TEST_F(PlannerScene, SinceShowsOnlyWhatChangedAfterTheRevision) {
  PlannerOptions options;
  options.since = 2;
  const json doc = planner(options);
  const json& since = doc["since"];
  EXPECT_EQ(since["revision"], 2);
  EXPECT_EQ(since["added"], json({lamp_.id}));
  EXPECT_EQ(since["moved"], json({mug_.id}));
  EXPECT_EQ(since["changed"], json({book_.id, ball_.id}));
  ASSERT_EQ(since["removed"].size(), 1u);
  EXPECT_EQ(since["removed"][0][0], plate_.id);
  ASSERT_EQ(doc["rooms"].size(), 1u) << "nothing in the kitchen changed: " << doc.dump();
  EXPECT_EQ(doc["rooms"][0]["surfaces"][0]["objects"].size(), 3u);
  EXPECT_EQ(doc["unplaced"]["objects"].size(), 1u) << "the ball turned uncertain";
  options.since = 4;
  const json none = planner(options);
  EXPECT_TRUE(none["rooms"].empty());
  EXPECT_TRUE(none["since"]["added"].empty());
  options.since = 9;
  EXPECT_THROW(planner(options), ExportError);
}

//! #16's large scene: 100 rooms of 3 surfaces and 20 objects, room r seen in frame r + 1 (so
//! the first rooms are the least relevant), a hammer in the first room.
class HundredRoomScene : public PlannerScene {
 protected:
  static constexpr int kRooms = 100;
  static constexpr int kObjectsPerRoom = 20;

  void SetUp() override {
    store_ = std::make_unique<Store>(Store::open(dir_ / "scene.db", OpenMode::kCreate));
    RevisionInfo map;
    map.kind = "map";
    std::vector<Node> surfaces;
    write(map, [&](RevisionWriter& writer) {
      for (int r = 0; r < kRooms; ++r) {
        const double x = 10.0 * r;
        const Node room = spawn(writer, Layer::kRoom, "room " + std::to_string(r),
                                testing::box(x, 0, 0, x + 8, 6, 3), std::nullopt);
        room_ids_.push_back(room.id);
        for (const std::string label : {"table", "shelf", "counter"}) {
          Node surface;  // a name of its own: names are unique per layer
          surface.layer = Layer::kSupport;
          surface.label = label;
          surface.name = label + " " + std::to_string(r);
          surface.box = testing::box(x + 1, 1, 0, x + 3, 2, 0.8);
          surface.parent_id = room.id;
          writer.spawn(surface, testing::event(EventKind::kMap));
          surfaces.push_back(surface);
        }
      }
    });
    const std::vector<std::string> labels = {"mug",     "plate", "book",     "lamp",   "bottle",
                                             "bowl",    "phone", "remote",   "cup",    "vase",
                                             "candle",  "clock", "towel",    "laptop", "pen",
                                             "stapler", "tape",  "scissors", "box",    "apple"};
    for (int r = 0; r < kRooms; ++r) {
      write(testing::frame(r + 1), [&](RevisionWriter& writer) {
        for (int n = 0; n < kObjectsPerRoom; ++n) {
          const double x = 10.0 * r + 1 + 0.09 * n;
          const std::string label = r == 0 && n == 7 ? "hammer" : labels[n];
          const Node object = seen(writer, label, testing::box(x, 1.2, 0.8, x + 0.08, 1.3, 0.9),
                                   surfaces[static_cast<std::size_t>(3 * r + n % 3)].id, n);
          if (label == "hammer") hammer_ = object;
        }
      });
    }
  }

  //! How many objects the export accounts for: rows, counts per label and folded totals.
  static std::int64_t objects_accounted(const json& doc) {
    std::int64_t objects = 0;
    for (const json& room : doc["rooms"]) {
      objects += static_cast<std::int64_t>(room.value("objects", json::array()).size());
      for (const json& surface : room.value("surfaces", json::array()))
        objects += static_cast<std::int64_t>(surface["objects"].size());
      if (room.contains("counts"))
        for (const auto& [label, count] : room["counts"]["objects"].items())
          objects += count.get<std::int64_t>();
    }
    if (doc.contains("folded"))
      for (const json& row : doc["folded"]["rooms"]) objects += row[2].get<std::int64_t>();
    return objects;
  }

  std::vector<std::int64_t> room_ids_;
  Node hammer_;
};

TEST_F(HundredRoomScene, BudgetsOfEverySizeAreKeptAndEveryRoomAndObjectIsAccountedFor) {
  const testing::SchemaValidator validator = schema();
  const std::int64_t full = planner()["tokens"];
  ASSERT_GT(full, 40000) << "the budgets below must bind";
  std::size_t expanded_before = 0;
  for (std::int64_t budget : {2500, 4000, 8000, 20000}) {
    PlannerOptions options;
    options.max_tokens = budget;
    const json doc = planner(options);
    EXPECT_THAT(validator.errors(doc), ElementsAre()) << budget;
    EXPECT_LE(doc["tokens"].get<std::int64_t>(), budget);
    EXPECT_EQ(doc["tokens"], estimate_tokens(doc.dump()));
    const std::size_t folded = doc.contains("folded") ? doc["folded"]["rooms"].size() : 0;
    EXPECT_EQ(doc["rooms"].size() + folded, static_cast<std::size_t>(kRooms)) << budget;
    EXPECT_EQ(objects_accounted(doc), kRooms * kObjectsPerRoom) << budget;
    EXPECT_GE(doc["rooms"].size(), expanded_before) << "a larger budget shows more rooms";
    expanded_before = doc["rooms"].size();
    if (folded > 0) {
      EXPECT_EQ(doc["folded"]["rooms"][0][0], room_ids_.front()) << "the least recent first";
    }
  }
}

// #16's target: 100 rooms and 2,000 objects fit 4,000 tokens and still hold what --focus found,
// though its room is the least recently seen.
TEST_F(HundredRoomScene, FourThousandTokensHoldTheFocusOfAHundredRooms) {
  PlannerOptions options;
  options.max_tokens = 4000;
  options.focus = {hammer_.id};
  options.focus_phrase = "the hammer";
  const json doc = planner(options);
  EXPECT_LE(doc["tokens"].get<std::int64_t>(), 4000);
  const json& first = room_named(doc, "room 0");
  EXPECT_NE(first["view"], "counts");
  bool found = false;
  for (const json& surface : first["surfaces"])
    for (const json& row : surface["objects"]) found = found || row[0] == hammer_.id;
  EXPECT_TRUE(found) << first.dump();
}

TEST(Tokens, TheEstimateCountsDigitsPunctuationAndLetterRuns) {
  EXPECT_EQ(estimate_tokens(""), 0u);
  EXPECT_EQ(estimate_tokens("[685,135,75]"), 7u) << "digits in threes";
  EXPECT_EQ(estimate_tokens("1234"), 2u);
  EXPECT_EQ(estimate_tokens("\"a mug\""), 4u) << "quote, a, mug, quote: spaces join words";
  EXPECT_EQ(estimate_tokens("persistent"), 2u) << "one per started 6 letters";
  EXPECT_EQ(estimate_tokens("Gr\xc3\xbc\xc3\x9f"
                            "e"),
            6u)
      << "a byte outside ASCII each";
  EXPECT_EQ(estimate_tokens("a\n\tb"), 4u);
}

TEST(Tokens, PretokensFollowTheTokenizersSplit) {
  EXPECT_EQ(pretoken_count("{\"label\":\"mug\"}"), 5u) << "{ \"label \": \"mug \"}";
  EXPECT_EQ(pretoken_count("12345"), 2u) << "digits in threes";
  EXPECT_EQ(pretoken_count("it's a red mug"), 5u);
  EXPECT_EQ(pretoken_count("a  b"), 3u) << "the last space goes with the word";
}

// tests/data/cl100k: planner outputs and their true cl100k counts (scripts/count-cl100k.sh, the
// npm package gpt-tokenizer): the estimate is never below the count, the floor never above it.
TEST(Tokens, TheTrueCountOfOurSamplesLiesBetweenTheFloorAndTheEstimate) {
  const std::string folder = std::string(LOST3DSG_SOURCE_DIR) + "/tests/data/cl100k/";
  std::istringstream counts(testing::read_file(folder + "counts.tsv"));
  int samples = 0;
  for (std::string file, count; counts >> file >> count; ++samples) {
    std::string text = testing::read_file(folder + file);
    if (!text.empty() && text.back() == '\n') text.pop_back();
    const std::size_t cl100k = std::stoul(count);
    EXPECT_GE(estimate_tokens(text), cl100k) << file;
    EXPECT_LE(pretoken_count(text), cl100k) << file;
  }
  EXPECT_EQ(samples, 4);
}

TEST_F(PlannerScene, TheEstimateIsAboveTheTokenizersFloorAndAdditiveOverRooms) {
  const json doc = planner();
  const std::string text = doc.dump();
  EXPECT_GT(estimate_tokens(text), pretoken_count(text));
  std::size_t rooms = 0;
  for (const json& room : doc["rooms"]) rooms += estimate_tokens(room.dump());
  json without = doc;
  without["rooms"] = json::array();
  EXPECT_EQ(estimate_tokens(without.dump()) + rooms + doc["rooms"].size() - 1,
            estimate_tokens(text));
}

}  // namespace
}  // namespace lost3dsg
