#include "engine/tracking/scene_update.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <set>

#include "engine/export/scene_export.h"
#include "engine/store/scene_graph.h"
#include "engine/store/scene_reader.h"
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
  EXPECT_EQ(updater.apply(ModeChange{Mode::kTracking, std::nullopt}).outcome,
            ApplyResult::Outcome::kUnchanged);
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
    const std::vector<Node> live = SceneReader(store).live_nodes();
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
  updater.apply(frame(2, {detection("mug", {1.4, 1.2, 0.75}, {1.5, 1.3, 0.85})}));
  updater.apply(frame(3, {detection("mug", {1.6, 1.2, 0.75}, {1.7, 1.3, 0.85})}));
  EXPECT_EQ(scene(2), after_first);
  const nlohmann::json latest = scene(4);
  const auto& mug = latest["rooms"][0]["surfaces"][0]["objects"][0];
  EXPECT_EQ(mug["label"], "mug");
  EXPECT_DOUBLE_EQ(mug["min"][0].get<double>(), 1.6) << "a new place: the latest box";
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

// Ingest accepts a box of no extent (max == min); a point on the table rests on it. A box that
// only touches the table's edge does not.
TEST_F(SceneUpdateTest, APointOnASurfaceRestsOnItABoxAtItsEdgeDoesNot) {
  updater.apply(frame(1, {detection("table", {1, 1, 0}, {2, 2, 0.75}),
                          detection("pen", {1.5, 1.5, 0.75}, {1.5, 1.5, 0.75}),
                          detection("dart", {2.5, 1.5, 0.75}, {2.5, 1.5, 0.75}),
                          detection("crate", {2, 1.2, 0.75}, {2.4, 1.6, 1.0})}));
  nlohmann::json s = scene(1);
  ASSERT_EQ(s["surfaces"].size(), 1u);
  ASSERT_EQ(s["surfaces"][0]["objects"].size(), 1u);
  EXPECT_EQ(s["surfaces"][0]["objects"][0]["label"], "pen");
  std::set<std::string> unplaced;
  for (const auto& node : s["unplaced"]) unplaced.insert(node["label"].get<std::string>());
  EXPECT_EQ(unplaced, (std::set<std::string>{"dart", "crate"})) << "beside the table, not on it";
}

// A sighting that changes the node is an event and a version; one that changes nothing (the same
// box and attributes) is only its observation, and the history stays the node's changes.
TEST_F(SceneUpdateTest, EveryChangeHasAnEventAndEveryDetectionAnObservation) {
  updater.apply(frame(1, {detection("mug", {0, 0, 0}, {0.1, 0.1, 0.1}),
                          detection("mug", {2, 0, 0}, {2.1, 0.1, 0.1})}));
  updater.apply(frame(2, {detection("mug", {0, 0, 0}, {0.1, 0.1, 0.1})}));  // unchanged
  // 6 cm: the mean of the three boxes moves 2 cm, more than box_tolerance.
  updater.apply(frame(3, {detection("mug", {0.06, 0, 0}, {0.16, 0.1, 0.1})}));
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
  EXPECT_EQ(count("SELECT count(*) FROM node_versions"), 3) << "two spawns and the 2 cm";
  EXPECT_EQ(count("SELECT n_updated FROM revisions WHERE rev = 2"), 1) << "still an update";
  const nlohmann::json at_2 = scene(2);
  const nlohmann::json& mug = at_2["unplaced"][0];
  EXPECT_EQ(mug["observations"], 2);
  EXPECT_EQ(mug["last_seen_seq"], 2);
  EXPECT_EQ(mug["provenance"], nlohmann::json::parse("[[1,0],[2,0]]"));
}

// A detector's boxes jitter by millimetres: the node's box is their running mean, and it moves
// (a new version) only when the mean drifts by more than box_tolerance.
std::vector<Frame> jittered_mug_frames(int count) {
  std::vector<Frame> frames;
  for (int i = 0; i < count; ++i) {
    const double offset = 0.004 * ((i % 4) - 1.5);  // -6, -2, +2, +6 mm, repeated
    const Eigen::Vector3d min(1 + offset, 1 - offset, 0);
    frames.push_back(frame(i + 1, {detection("mug", min, min + Eigen::Vector3d(0.1, 0.1, 0.1))}));
  }
  return frames;
}

TEST_F(SceneUpdateTest, AJitteringDetectorNeitherMovesTheNodeNorWritesAVersionPerFrame) {
  for (const Frame& f : jittered_mug_frames(20)) updater.apply(f);
  const std::vector<Node> live = SceneReader(store).live_nodes();
  ASSERT_EQ(live.size(), 1u);
  auto mean = store.db().prepare("SELECT mean_min_x, mean_min_y, mean_samples FROM nodes");
  ASSERT_TRUE(mean.step());
  EXPECT_NEAR(mean.column_double(0), 1, 0.002) << "the mean of -6..+6 mm";
  EXPECT_NEAR(mean.column_double(1), 1, 0.002);
  EXPECT_EQ(mean.column_int(2), 8) << "box_window";
  EXPECT_NEAR(live[0].box.min.x(), mean.column_double(0), 0.01) << "within box_tolerance";
  auto versions = store.db().prepare("SELECT count(*) FROM node_versions");
  versions.step();
  EXPECT_LE(versions.column_int(0), 3) << "20 sightings";
  EXPECT_EQ(live[0].observations, 20);

  // box_window 1 and box_tolerance 0 (the paper's values): the latest detection's box, a version
  // per sighting.
  testing::TempDir other;
  Store latest_store = Store::open(other / "latest.db", OpenMode::kCreate);
  SceneUpdater latest{latest_store,
                      UpdateConfig::with_overrides(UpdateConfig::builtin("default"),
                                                   {{"box_window", 1}, {"box_tolerance", 0}})};
  for (const Frame& f : jittered_mug_frames(20)) latest.apply(f);
  EXPECT_EQ(SceneReader(latest_store).live_nodes()[0].box.min,
            jittered_mug_frames(20).back().detections[0].box.min);
  auto latest_versions = latest_store.db().prepare("SELECT count(*) FROM node_versions");
  latest_versions.step();
  EXPECT_EQ(latest_versions.column_int(0), 20);
}

TEST_F(SceneUpdateTest, ABoxThatLeavesTheMeanStartsItAgain) {
  for (const Frame& f : jittered_mug_frames(8)) updater.apply(f);
  // 15 cm: beyond half the box diagonal (8.7 cm) from the mean, within the near gate.
  const Eigen::Vector3d moved(1.15, 1, 0);
  updater.apply(frame(9, {detection("mug", moved, moved + Eigen::Vector3d(0.1, 0.1, 0.1))}));
  const std::vector<Node> live = SceneReader(store).live_nodes();
  ASSERT_EQ(live.size(), 1u);
  EXPECT_EQ(live[0].box.min, moved);
}

// A laptop's box is 2 cm tall: jitter of 2.4 cm in height makes boxes that do not even overlap,
// and still is jitter, not a new place.
TEST_F(SceneUpdateTest, AFlatObjectsJitterInHeightIsJitterToo) {
  for (int i = 0; i < 12; ++i) {
    const Eigen::Vector3d min(1, 1, i % 2 == 0 ? 0.75 : 0.774);
    updater.apply(frame(i + 1, {detection("laptop", min, min + Eigen::Vector3d(0.3, 0.25, 0.02))}));
  }
  auto versions = store.db().prepare("SELECT count(*) FROM node_versions");
  versions.step();
  EXPECT_LE(versions.column_int(0), 4) << "12 sightings";
}

TEST(SceneUpdateRestart, TheMeanBoxContinuesAcrossARestart) {
  testing::TempDir dir;
  Store straight = Store::open(dir / "straight.db", OpenMode::kCreate);
  Store restarted = Store::open(dir / "restarted.db", OpenMode::kCreate);
  const std::vector<Frame> frames = jittered_mug_frames(12);
  {
    SceneUpdater updater{straight, UpdateConfig::builtin("default")};
    for (const Frame& f : frames) updater.apply(f);
  }
  for (std::size_t half : {std::size_t{0}, std::size_t{6}}) {
    SceneUpdater updater{restarted, UpdateConfig::builtin("default")};
    for (std::size_t i = half; i < half + 6; ++i) updater.apply(frames[i]);
  }
  EXPECT_EQ(SceneReader(restarted).live_nodes()[0].box, SceneReader(straight).live_nodes()[0].box);
  auto mean = [](Store& store) {
    auto stmt = store.db().prepare("SELECT mean_min_x, mean_samples FROM nodes");
    stmt.step();
    return std::pair(stmt.column_double(0), stmt.column_int(1));
  };
  EXPECT_EQ(mean(restarted), mean(straight));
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
  EXPECT_EQ(SceneReader(store).live_nodes().size(), 1u);
}

// Fault injection in the manner of SQLite's own tests: the file may grow by only k pages
// (PRAGMA max_page_count) for k = 0, 1, 2, ... until a frame fits, so the disk fills at every
// write of the frame in turn. Each failure says so, rolls the frame back whole and leaves the file
// sound; a new updater (a restart) continues, and the end is the scene of a run that never failed.
TEST(SceneUpdateFaults, ADiskFullAtAnyWriteOfAFrameRollsItBackAndARestartContinues) {
  testing::TempDir dir;
  const SimilarityModels models = SimilarityModels::load_default();
  const UpdateConfig config = UpdateConfig::builtin("default");
  std::vector<Frame> frames;
  for (int seq = 1; seq <= 6; ++seq) {
    std::vector<Detection> detections;
    for (int i = 0; i < 8; ++i) {
      const Eigen::Vector3d min(0.5 * i, 0.01 * seq, 0);
      Detection d = detection(i % 2 ? "mug" : "book", min, min + Eigen::Vector3d(0.1, 0.1, 0.1));
      d.description =
          "object number " + std::to_string(i) + " seen in frame " + std::to_string(seq);
      detections.push_back(d);
    }
    frames.push_back(frame(seq, detections));
  }
  Store straight = Store::open(dir / "straight.db", OpenMode::kCreate);
  {
    SceneUpdater updater{straight, config, models};
    for (const Frame& f : frames) updater.apply(f);
  }
  Store faulty = Store::open(dir / "faulty.db", OpenMode::kCreate);
  int failures = 0;
  for (const Frame& f : frames) {
    for (std::int64_t room = 0;; ++room) {
      const std::int64_t head = faulty.head_revision();
      SceneUpdater updater{faulty, config, models};
      faulty.db().exec("PRAGMA max_page_count = " +
                       std::to_string(faulty.db().pragma_int("page_count") + room));
      try {
        updater.apply(f);
        faulty.db().exec("PRAGMA max_page_count = 1073741823");
        break;
      } catch (const std::exception& error) {
        ++failures;
        EXPECT_THAT(error.what(), ::testing::HasSubstr("the disk is full")) << error.what();
        faulty.db().exec("PRAGMA max_page_count = 1073741823");
        EXPECT_EQ(faulty.head_revision(), head) << "frame " << f.seq << " rolled back";
        auto check = faulty.db().prepare("PRAGMA quick_check");
        ASSERT_TRUE(check.step());
        EXPECT_EQ(check.column_text(0), "ok");
      }
      ASSERT_LT(room, 200) << "frame " << f.seq << " never fitted";
    }
  }
  EXPECT_GE(failures, static_cast<int>(frames.size())) << "every frame met a full disk";
  EXPECT_EQ(faulty.head_revision(), straight.head_revision());
  EXPECT_EQ(export_scene(faulty, {faulty.head_revision(), true}),
            export_scene(straight, {straight.head_revision(), true}));
}

}  // namespace
}  // namespace lost3dsg
