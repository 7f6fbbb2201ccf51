// The planner export (engine/export/planner_export.h) on a two-room scene written through
// RevisionWriter: its JSON against docs/planner.schema.json, its rows, the budget, the focus,
// --expand, --collapse and --since.
#include "engine/export/planner_export.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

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
  options.max_tokens = 320;
  doc = planner(options);
  EXPECT_LE(doc["tokens"].get<std::int64_t>(), 320);
  EXPECT_EQ(room_named(doc, "kitchen")["view"], "summary");
  EXPECT_EQ(room_named(doc, "kitchen")["hidden"], json({{"objects", 1}, {"surfaces", 1}}));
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
