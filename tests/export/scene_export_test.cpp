// The scene export (engine/export/scene_export.h) on scenes written through RevisionWriter: the
// text export_scene_json() writes is the tree export_scene() returns, at the head (read from
// `nodes`) and at past revisions (read from node_versions by either access path), whatever the
// texts hold.
#include "engine/export/scene_export.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/store/scene_graph.h"
#include "engine/store/store.h"
#include "tests/support/scene_writing.h"
#include "tests/support/test_support.h"

namespace lost3dsg {
namespace {

using nlohmann::json;

using testing::box;
using testing::frame;

EventRecord event(EventKind kind) { return {kind, "test", std::nullopt, nullptr}; }

//! rev 1 map: a kitchen and its table. rev 2 (seq 1): a mug on the table, a box on the floor,
//! a ball outside. rev 3 (seq 2): the mug moves to the floor, the ball is uncertain.
//! rev 4 (seq 3): the box is removed.
class ExportedScene : public ::testing::Test {
 protected:
  void SetUp() override {
    store_ = std::make_unique<Store>(Store::open(dir_ / "scene.db", OpenMode::kCreate));
    {
      RevisionInfo map;
      map.kind = "map";
      RevisionWriter writer(*store_, map);
      kitchen_.layer = Layer::kRoom;
      kitchen_.name = kitchen_.label = "kitchen";
      kitchen_.box = box(0, 0, 0, 5, 4, 3);
      writer.spawn(kitchen_, event(EventKind::kMap));
      table_.layer = Layer::kSupport;
      table_.name = "kitchen table";
      table_.label = "table";
      table_.parent_id = kitchen_.id;
      table_.box = box(1, 1, 0, 2, 2, 0.75);
      writer.spawn(table_, event(EventKind::kMap));
      writer.commit();
    }
    {
      RevisionWriter writer(*store_, frame(1));
      mug_.label = "mug";
      mug_.color = "blue";
      mug_.description = "mug with a \"logo\",\\ a tab\there, a line\nand \x01 Grüße \xff!";
      mug_.box = box(1.2, 1.2, 0.75, 1.3, 1.3, 0.85);
      mug_.parent_id = table_.id;
      mug_.first_seen_seq = mug_.last_seen_seq = 1;
      writer.spawn(mug_, event(EventKind::kSpawn));
      box_.label = "box";
      box_.box = box(3, 3, 0, 3.5, 3.5, 0.5);
      box_.parent_id = kitchen_.id;
      writer.spawn(box_, event(EventKind::kSpawn));
      ball_.label = "ball";
      ball_.box = box(9, 9, 0, 9.25, 9.25, 0.25);
      writer.spawn(ball_, event(EventKind::kSpawn));
      writer.commit();
    }
    {
      RevisionWriter writer(*store_, frame(2));
      mug_.box = box(4, 1, 0, 4.1, 1.1, 0.1);
      mug_.parent_id = kitchen_.id;
      writer.update(mug_, event(EventKind::kMove));
      ball_.state = NodeState::kUncertain;
      writer.update(ball_, event(EventKind::kUncertain));
      writer.commit();
    }
    {
      RevisionWriter writer(*store_, frame(3));
      writer.remove(box_.id, event(EventKind::kRemove));
      writer.commit();
    }
  }

  json exported(std::int64_t revision) { return export_scene(*store_, {revision, false}); }

  testing::TempDir dir_;
  std::unique_ptr<Store> store_;
  Node kitchen_, table_, mug_, box_, ball_;
};

TEST_F(ExportedScene, TextAndTreeAreTheSameScene) {
  for (std::int64_t revision = 0; revision <= 4; ++revision) {
    for (bool provenance : {false, true}) {
      const std::string text = export_scene_json(*store_, {revision, provenance});
      EXPECT_EQ(json::parse(text), export_scene(*store_, {revision, provenance})) << revision;
      // Compact, members in alphabetical order, escapes as nlohmann writes them (these numbers
      // have one shortest form, which both print).
      EXPECT_EQ(text, json::parse(text).dump()) << revision;
    }
  }
}

TEST_F(ExportedScene, PlacesEveryNodeAsItWasAtTheRevision) {
  json scene = exported(2);
  EXPECT_EQ(scene["revision"], 2);
  EXPECT_EQ(scene["seq"], 1);
  EXPECT_EQ(scene["stamp"], 1010.0);
  ASSERT_EQ(scene["rooms"].size(), 1u);
  const json& room = scene["rooms"][0];
  EXPECT_EQ(room["name"], "kitchen");
  ASSERT_EQ(room["surfaces"].size(), 1u);
  EXPECT_EQ(room["surfaces"][0]["name"], "kitchen table");
  ASSERT_EQ(room["surfaces"][0]["objects"].size(), 1u);
  EXPECT_EQ(room["surfaces"][0]["objects"][0]["id"], mug_.id);
  ASSERT_EQ(room["objects"].size(), 1u);
  EXPECT_EQ(room["objects"][0]["label"], "box");
  ASSERT_EQ(scene["unplaced"].size(), 1u);
  EXPECT_EQ(scene["unplaced"][0]["label"], "ball");
  EXPECT_TRUE(scene["uncertain"].empty());

  scene = exported(4);  // the head
  EXPECT_TRUE(scene["rooms"][0]["surfaces"][0]["objects"].empty());
  ASSERT_EQ(scene["rooms"][0]["objects"].size(), 1u) << "the mug, moved; the box removed";
  EXPECT_EQ(scene["rooms"][0]["objects"][0]["id"], mug_.id);
  EXPECT_EQ(scene["rooms"][0]["objects"][0]["min"], json({4.0, 1.0, 0.0}));
  ASSERT_EQ(scene["uncertain"].size(), 1u);
  EXPECT_EQ(scene["uncertain"][0]["state"], "uncertain");
  EXPECT_TRUE(scene["unplaced"].empty());

  scene = exported(0);
  EXPECT_TRUE(scene["rooms"].empty());
  EXPECT_TRUE(scene["seq"].is_null());
}

TEST_F(ExportedScene, TheHeadReadFromNodesEqualsItsVersions) {
  const json head = exported(4);
  {
    RevisionWriter writer(*store_, frame(4));  // a revision that changes none of those nodes
    Node plate;
    plate.label = "plate";
    plate.box = box(20, 20, 0, 20.2, 20.2, 0.02);
    writer.spawn(plate, event(EventKind::kSpawn));
    writer.commit();
  }
  json past = exported(4);  // now read from node_versions
  EXPECT_EQ(past, head);
  for (VersionsAccess access : {VersionsAccess::kAliveIndex, VersionsAccess::kByNode}) {
    auto ids = store_->db().prepare("SELECT count(*) " + Store::versions_alive_at(access, "?1"));
    ids.bind(1, 4);
    ASSERT_TRUE(ids.step());
    EXPECT_EQ(ids.column_int(0), 4) << "kitchen, table, mug, ball";
  }
}

// Sightings that change nothing write no version: a past revision counts them from observations,
// including one after an update of the same node in the same revision (the paper profile lets
// two detections of a frame take one node).
TEST_F(ExportedScene, SightingsWithoutAVersionCountAtPastRevisions) {
  auto sight = [&](RevisionWriter& writer, int det_index, std::int64_t seq) {
    Detection seen;
    seen.label = mug_.label;
    seen.box = mug_.box;
    writer.add_observation(det_index, seen, mug_.id, "update", {});
    mug_.last_seen_seq = seq;
    ++mug_.observations;
    writer.sight(mug_);
  };
  {
    RevisionWriter writer(*store_, frame(4));
    sight(writer, 0, 4);
    writer.commit();
  }
  {
    RevisionWriter writer(*store_, frame(5));
    mug_.color = "green";
    writer.update(mug_, event(EventKind::kUpdate));
    sight(writer, 1, 5);
    writer.commit();
  }
  const json at_5 = exported(6), at_4 = exported(5);
  {
    RevisionWriter writer(*store_, frame(6));
    sight(writer, 0, 6);
    writer.commit();
  }
  EXPECT_EQ(exported(6), at_5);
  EXPECT_EQ(exported(5), at_4);
  auto mug_in = [](const json& scene) { return scene["rooms"][0]["objects"][0]; };
  ASSERT_EQ(mug_in(at_5)["label"], "mug");
  EXPECT_EQ(mug_in(at_5)["color"], "green");
  EXPECT_EQ(mug_in(at_5)["last_seen_seq"], 5);
  EXPECT_EQ(mug_in(at_5)["observations"], 2);
  EXPECT_EQ(mug_in(at_4)["observations"], 1);
  EXPECT_EQ(mug_in(exported(7))["observations"], 3);
}

TEST_F(ExportedScene, TextsComeBackAsStoredAndNumbersAsDoubles) {
  const std::string text = export_scene_json(*store_, {2, false});
  const json mug = json::parse(text)["rooms"][0]["surfaces"][0]["objects"][0];
  EXPECT_EQ(mug["description"],
            "mug with a \"logo\",\\ a tab\there, a line\nand \x01 Grüße \xEF\xBF\xBD!")
      << "escapes read back; the invalid byte is U+FFFD";
  EXPECT_THAT(text, ::testing::HasSubstr(R"(\"logo\",\\ a tab\there, a line\nand \u0001 Grüße)"));
  EXPECT_TRUE(mug["min"][0].is_number_float());
  EXPECT_THAT(text, ::testing::HasSubstr(R"("min":[1.2,1.2,0.75])"));
  EXPECT_THAT(text, ::testing::HasSubstr(R"("max":[5.0,4.0,3.0])")) << "the room";
  EXPECT_TRUE(mug["color"] == "blue" && mug["material"].is_null());
}

}  // namespace
}  // namespace lost3dsg
