// Compaction (engine/store/compaction.h): which observations lose their texts, which keep them,
// and that nothing the scene at a revision is read from changes.
#include <gtest/gtest.h>

#include <array>
#include <string>
#include <vector>

#include "engine/store/compaction.h"
#include "engine/store/scene_graph.h"
#include "engine/store/scene_reader.h"
#include "tests/support/scene_writing.h"
#include "tests/support/test_support.h"

namespace lost3dsg {
namespace {

using testing::box;
using testing::frame;

Detection seen_mug() {
  Detection d;
  d.label = "mug";
  d.color = "blue";
  d.material = "ceramic";
  d.description = "a blue ceramic mug with a chipped rim";
  d.box = box(1, 1, 0.75, 1.1, 1.1, 0.85);
  d.truth = "mug-1";
  return d;
}

class CompactionTest : public ::testing::Test {
 protected:
  // Frames of seq 1..5 (stamps 1010..1050): the mug is seen in each; a detection of seq 2 waits
  // for a second sighting.
  void SetUp() override {
    Node mug;
    mug.label = "mug";
    mug.box = seen_mug().box;
    for (std::int64_t seq = 1; seq <= 5; ++seq) {
      RevisionWriter writer(store_, frame(seq));
      if (seq == 1) writer.spawn(mug, {EventKind::kSpawn, "new", std::nullopt, nullptr});
      const std::int64_t o = writer.add_observation(0, seen_mug(), mug.id, "update", {});
      if (seq > 1) writer.resolve_observation(o, mug.id, "update");
      if (seq == 2) writer.add_observation(1, seen_mug(), std::nullopt, "pending", {});
      writer.commit();
    }
  }

  //! The nodes right after `revision`: id, observations and last seen seq.
  std::vector<std::array<std::int64_t, 3>> nodes_at(std::int64_t revision) {
    std::vector<std::array<std::int64_t, 3>> out;
    SceneReader(store_).for_each_node_at(revision, [&](const NodeAtRevision& node) {
      out.push_back({node.id, node.observations, node.last_seen_seq.value_or(-1)});
    });
    return out;
  }

  std::int64_t count(const std::string& where) {
    auto stmt = store_.db().prepare("SELECT count(*) FROM observations WHERE " + where);
    stmt.step();
    return stmt.column_int(0);
  }

  testing::TempDir dir_;
  Store store_ = Store::open(dir_ / "scene.db", OpenMode::kCreate);
};

TEST_F(CompactionTest, OlderSightingsLoseTheirTextsAndKeepWhatTheSceneIsReadFrom) {
  const auto before = nodes_at(3);
  ASSERT_EQ(before.size(), 1u);
  EXPECT_EQ(before[0][1], 2) << "the sightings of seq 2 and 3, after its version began";
  const auto before_first = nodes_at(1);
  // The newest frame is at 1050: a retention of 25 s keeps seq 3 (1030) on, compacts seq 1..2.
  const Compaction done = compact_observations(store_, 25);
  ASSERT_TRUE(done.through_revision);
  EXPECT_EQ(done.through_seq, 2);
  EXPECT_EQ(done.observations, 2) << "the sightings of seq 1 and 2, not the pending one";
  EXPECT_EQ(count("description IS NULL AND color IS NULL AND material IS NULL AND truth IS NULL"),
            2);
  EXPECT_EQ(count("decision = 'pending' AND description IS NOT NULL"), 1);
  EXPECT_EQ(count("label = 'mug'"), 6) << "every row stays, with its label";
  EXPECT_EQ(nodes_at(3), before);
  EXPECT_EQ(nodes_at(1), before_first) << "and at a compacted revision";
  EXPECT_EQ(compact_observations(store_, 25).observations, 0) << "done once";
}

TEST_F(CompactionTest, TheEmbeddingCacheKeepsTheTextsStillCompared) {
  store_.db().exec(
      "UPDATE nodes SET description = 'a mug with a chipped rim'; INSERT INTO embeddings (model, "
      "text, dim, vector) VALUES ('m', 'a mug with a chipped rim', 1, x'00000000'), ('m', 'a blue "
      "ceramic mug with a chipped rim', 1, x'00000000'), ('m', 'a red hammer', 1, x'00000000')");
  const Compaction done = compact_observations(store_, 25);
  EXPECT_EQ(done.cached_texts, 1);
  std::vector<std::string> kept;
  auto stmt = store_.db().prepare("SELECT text FROM embeddings ORDER BY text");
  while (stmt.step()) kept.push_back(stmt.column_text(0));
  EXPECT_EQ(kept, (std::vector<std::string>{"a blue ceramic mug with a chipped rim",
                                            "a mug with a chipped rim"}))
      << "the node's description and the kept detections' stay; the hammer's goes";
}

TEST_F(CompactionTest, ARetentionLongerThanTheRunCompactsNothing) {
  EXPECT_FALSE(compact_observations(store_, 3600).through_revision);
  EXPECT_EQ(count("description IS NULL"), 0);
  EXPECT_THROW(compact_observations(store_, -1), std::invalid_argument);
}

}  // namespace
}  // namespace lost3dsg
