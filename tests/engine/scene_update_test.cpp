#include "engine/scene_update.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/scene_export.h"
#include "engine/scene_graph.h"
#include "tests/support/test_support.h"

namespace lost3dsg {
namespace {

Detection detection(const std::string& label, Eigen::Vector3d min, Eigen::Vector3d max) {
  Detection d;
  d.label = label;
  d.box = {min, max};
  return d;
}

Frame frame(std::int64_t seq, std::vector<Detection> detections) {
  Frame f;
  f.seq = seq;
  f.stamp = 1000.0 + static_cast<double>(seq);
  f.detections = std::move(detections);
  return f;
}

class SceneUpdateTest : public ::testing::Test {
 protected:
  testing::TempDir dir;
  Store store = Store::open(dir / "scene.db", OpenMode::kCreate);
  SceneUpdater updater{store, UpdateConfig::builtin("default")};

  nlohmann::json scene(std::int64_t revision) { return export_scene(store, {revision, true}); }
};

TEST_F(SceneUpdateTest, EachFrameIsOneRevision) {
  EXPECT_EQ(updater.apply(frame(1, {detection("mug", {0, 0, 0}, {0.1, 0.1, 0.1})})).revision, 1);
  EXPECT_EQ(updater.apply(frame(2, {})).revision, 2);
  EXPECT_EQ(store.head_revision(), 2);
}

TEST_F(SceneUpdateTest, DuplicateAndOldSeqAreSkippedPerSource) {
  updater.apply(frame(5, {detection("mug", {0, 0, 0}, {0.1, 0.1, 0.1})}));
  EXPECT_EQ(updater.apply(frame(5, {})).outcome, ApplyResult::Outcome::kDuplicate);
  EXPECT_EQ(updater.apply(frame(3, {})).outcome, ApplyResult::Outcome::kDuplicate);
  Frame other = frame(3, {});
  other.source = "tiago-2";
  EXPECT_EQ(updater.apply(other).outcome, ApplyResult::Outcome::kApplied);
  EXPECT_EQ(store.head_revision(), 2);
}

TEST_F(SceneUpdateTest, ModeLinesAndUnchangedMapsMakeNoRevision) {
  MapUpdate map{{{"kitchen", {{0, 0, 0}, {5, 4, 3}}}}, {}};
  EXPECT_EQ(updater.apply(map).outcome, ApplyResult::Outcome::kApplied);
  EXPECT_EQ(updater.apply(map).outcome, ApplyResult::Outcome::kUnchanged);
  EXPECT_EQ(updater.apply(ModeChange{Mode::kTracking}).outcome, ApplyResult::Outcome::kUnchanged);
  EXPECT_EQ(store.head_revision(), 1);
  updater.apply(frame(1, {}));
  auto mode = store.db().prepare("SELECT mode FROM revisions WHERE rev = 2");
  ASSERT_TRUE(mode.step());
  EXPECT_EQ(mode.column_text(0), "tracking");
}

// The R*Tree is a filter: whatever the box did, its entry must contain the node's exact box, and
// it is rewritten only when the box leaves the entry's slack.
TEST_F(SceneUpdateTest, TheRTreeEntryAlwaysContainsTheExactBox) {
  auto entry = [&](std::int64_t id) {
    auto stmt = store.db().prepare(
        "SELECT min_x, max_x, min_y, max_y, min_z, max_z FROM node_boxes WHERE node_id = ?1");
    stmt.bind(1, id);
    EXPECT_TRUE(stmt.step());
    return Box{{stmt.column_double(0), stmt.column_double(2), stmt.column_double(4)},
               {stmt.column_double(1), stmt.column_double(3), stmt.column_double(5)}};
  };
  std::vector<Box> entries;
  const double shifts[] = {0, 0.004, -0.006, 0.2, 0.201};  // jitter, jitter, a move, jitter
  for (std::size_t i = 0; i < std::size(shifts); ++i) {
    const Eigen::Vector3d at(shifts[i], 0, 0);
    updater.apply(frame(static_cast<std::int64_t>(i) + 1,
                        {detection("mug", at, at + Eigen::Vector3d(0.1, 0.1, 0.1))}));
    const std::vector<Node> live = load_live_nodes(store);
    ASSERT_EQ(live.size(), 1u);
    const Box box = live[0].box, stored = entry(live[0].id);
    EXPECT_TRUE((stored.min.array() <= box.min.array()).all() &&
                (stored.max.array() >= box.max.array()).all())
        << "seq " << i + 1;
    entries.push_back(stored);
  }
  EXPECT_EQ(entries[1].min, entries[0].min) << "a few millimetres: the entry stays";
  EXPECT_NE(entries[3].min, entries[2].min) << "the box left the slack: rewritten";
}

TEST_F(SceneUpdateTest, PastRevisionsStayExact) {
  updater.apply(MapUpdate{{{"lab", {{0, 0, 0}, {6, 5, 3}}}}, {}});
  updater.apply(frame(1, {detection("table", {1, 1, 0}, {2, 2, 0.75}),
                          detection("mug", {1.2, 1.2, 0.75}, {1.3, 1.3, 0.85})}));
  const nlohmann::json after_first = scene(2);
  updater.apply(frame(2, {detection("mug", {1.25, 1.2, 0.75}, {1.35, 1.3, 0.85})}));
  updater.apply(frame(3, {detection("mug", {1.3, 1.2, 0.75}, {1.4, 1.3, 0.85})}));
  EXPECT_EQ(scene(2), after_first);
  const nlohmann::json latest = scene(4);
  const auto& mug = latest["rooms"][0]["surfaces"][0]["objects"][0];
  EXPECT_EQ(mug["label"], "mug");
  EXPECT_DOUBLE_EQ(mug["min"][0].get<double>(), 1.3);
  EXPECT_EQ(mug["observations"], 3);
  EXPECT_EQ(mug["provenance"], nlohmann::json::parse("[[1,1],[2,0],[3,0]]"));
  EXPECT_EQ(scene(0)["rooms"], nlohmann::json::array());
}

TEST_F(SceneUpdateTest, ObjectsHangUnderTheSurfaceTheyRestOn) {
  updater.apply(MapUpdate{{{"lab", {{0, 0, 0}, {6, 5, 3}}}}, {}});
  updater.apply(frame(1, {detection("table", {1, 1, 0}, {2, 2, 0.75}),
                          detection("mug", {1.2, 1.2, 0.76}, {1.3, 1.3, 0.85}),
                          detection("ball", {3, 3, 0}, {3.2, 3.2, 0.2}),
                          detection("kite", {9, 9, 0}, {9.5, 9.5, 0.1})}));
  nlohmann::json s = scene(2);
  ASSERT_EQ(s["rooms"].size(), 1u);
  const auto& room = s["rooms"][0];
  ASSERT_EQ(room["surfaces"].size(), 1u);
  EXPECT_EQ(room["surfaces"][0]["label"], "table");
  EXPECT_EQ(room["surfaces"][0]["objects"][0]["label"], "mug");
  EXPECT_EQ(room["objects"][0]["label"], "ball");
  EXPECT_EQ(s["unplaced"][0]["label"], "kite");
}

// A sighting that changes the node is an event and a version; one that changes nothing (the same
// box and attributes) is only its observation, and the history stays the node's changes.
TEST_F(SceneUpdateTest, EveryChangeHasAnEventAndEveryDetectionAnObservation) {
  updater.apply(frame(1, {detection("mug", {0, 0, 0}, {0.1, 0.1, 0.1}),
                          detection("mug", {2, 0, 0}, {2.1, 0.1, 0.1})}));
  updater.apply(frame(2, {detection("mug", {0, 0, 0}, {0.1, 0.1, 0.1})}));  // unchanged
  updater.apply(frame(3, {detection("mug", {0.01, 0, 0}, {0.11, 0.1, 0.1})}));  // 1 cm
  auto count = [&](const std::string& sql) {
    auto stmt = store.db().prepare(sql);
    stmt.step();
    return stmt.column_int(0);
  };
  EXPECT_EQ(count("SELECT count(*) FROM observations WHERE node_id IS NOT NULL"), 4);
  EXPECT_EQ(count("SELECT count(*) FROM events WHERE kind = 'spawn'"), 2);
  EXPECT_EQ(count("SELECT count(*) FROM events WHERE kind = 'update'"), 1);
  EXPECT_EQ(count("SELECT count(*) FROM events WHERE kind = 'update' AND rev = 3"), 1);
  EXPECT_EQ(count("SELECT count(*) FROM events WHERE reason = ''"), 0);
  EXPECT_EQ(count("SELECT count(*) FROM node_versions"), 3) << "two spawns and the 1 cm";
  EXPECT_EQ(count("SELECT n_updated FROM revisions WHERE rev = 2"), 1) << "still an update";
  const nlohmann::json at_2 = scene(2);
  const nlohmann::json& mug = at_2["unplaced"][0];
  EXPECT_EQ(mug["observations"], 2);
  EXPECT_EQ(mug["last_seen_seq"], 2);
  EXPECT_EQ(mug["provenance"], nlohmann::json::parse("[[1,0],[2,0]]"));
}

TEST_F(SceneUpdateTest, AFailedRevisionLeavesNoTrace) {
  updater.apply(frame(1, {detection("mug", {0, 0, 0}, {0.1, 0.1, 0.1})}));
  {
    RevisionInfo info;
    info.kind = "frame";
    RevisionWriter writer(store, info);
    Node node;
    node.label = "ghost";
    writer.spawn(node, {EventKind::kSpawn, "test", std::nullopt, nullptr});
    // no commit: the destructor rolls back
  }
  EXPECT_EQ(store.head_revision(), 1);
  EXPECT_EQ(load_live_nodes(store).size(), 1u);
}

}  // namespace
}  // namespace lost3dsg
