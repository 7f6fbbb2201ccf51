// tests/store/backend_contract_test.cpp: the store's contract as the rest of the engine relies
// on it, through the public API only (Store, RevisionWriter, SceneReader), over every backend a
// factory can open fresh and writable. Today: SQLite in a file and in memory; a second backend
// (docs/architecture.md, "The store's contract, for a second backend") is added to kBackends.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <functional>
#include <map>
#include <optional>
#include <string>

#include "engine/store/scene_graph.h"
#include "engine/store/scene_reader.h"
#include "engine/store/store.h"
#include "tests/support/scene_writing.h"
#include "tests/support/test_support.h"

namespace lost3dsg {
namespace {

using testing::box;
using ::testing::ElementsAre;
using ::testing::Field;
using testing::frame;
using ::testing::Pair;

//! A way to make a fresh, empty, writable store; `dir` is a new folder it may use.
struct Backend {
  std::string name;
  std::function<Store(const std::filesystem::path& dir)> open;
};

void PrintTo(const Backend& backend, std::ostream* out) { *out << backend.name; }

const Backend kBackends[] = {
    {"SqliteFile",
     [](const std::filesystem::path& dir) {
       return Store::open(dir / "scene.db", OpenMode::kCreate);
     }},
    {"SqliteMemory",
     [](const std::filesystem::path&) { return Store::open(":memory:", OpenMode::kCreate); }},
};

EventRecord event(EventKind kind, std::string reason = "test") {
  return {kind, std::move(reason), std::nullopt, nullptr};
}

RevisionInfo map_revision() {
  RevisionInfo info;
  info.kind = "map";
  return info;
}

//! An object with every field of its state set.
Node mug() {
  Node node;
  node.label = "mug";
  node.color = "red";
  node.material = "ceramic";
  node.description = "a red mug with a chipped handle";
  node.box = box(1, 1, 0.75, 1.1, 1.1, 0.85);
  node.first_seen_seq = node.last_seen_seq = 1;
  node.observations = 1;
  return node;
}

class BackendContract : public ::testing::TestWithParam<Backend> {
 protected:
  void SetUp() override { store_.emplace(GetParam().open(dir_.path())); }

  Store& store() { return *store_; }
  SceneReader reader() { return SceneReader(*store_); }

  //! The nodes alive right after `revision`, by id.
  std::map<std::int64_t, Node> nodes_at(std::int64_t revision) {
    std::map<std::int64_t, Node> nodes;
    reader().for_each_node_at(
        revision, [&](const NodeAtRevision& node) { nodes[node.id] = owned_node(node); });
    return nodes;
  }

  //! Commits one revision of `info` in which `write` makes its changes; returns its number.
  std::int64_t commit(const RevisionInfo& info,
                      const std::function<void(RevisionWriter&)>& write = {}) {
    RevisionWriter writer(store(), info);
    if (write) write(writer);
    writer.commit();
    return writer.revision();
  }

  testing::TempDir dir_;
  std::optional<Store> store_;
};

INSTANTIATE_TEST_SUITE_P(Backends, BackendContract, ::testing::ValuesIn(kBackends),
                         [](const auto& info) { return info.param.name; });

// ---- revisions

TEST_P(BackendContract, RevisionsAreNumberedFromOneOnePerCommittedWriter) {
  EXPECT_EQ(store().head_revision(), 0);
  EXPECT_TRUE(store().has_revision(0)) << "the empty scene";
  EXPECT_FALSE(store().has_revision(1));
  EXPECT_EQ(commit(map_revision()), 1);
  EXPECT_EQ(commit(frame(1)), 2);
  EXPECT_EQ(store().head_revision(), 2);
  EXPECT_TRUE(store().has_revision(1));
  EXPECT_TRUE(store().has_revision(2));
  EXPECT_FALSE(store().has_revision(3));
}

TEST_P(BackendContract, AWriterDestroyedWithoutCommitLeavesNothingAndNoGap) {
  commit(frame(1));
  {
    RevisionWriter writer(store(), frame(2));
    EXPECT_EQ(writer.revision(), 2);
    Node node = mug();
    writer.spawn(node, event(EventKind::kSpawn));
    writer.add_observation(0, Detection{}, node.id, "spawn", {});
    writer.vote(node.id, "mug", "red", std::nullopt);
    store().save_source_state("test", {2, Mode::kTracking});
  }
  EXPECT_EQ(store().head_revision(), 1);
  EXPECT_FALSE(store().has_revision(2));
  EXPECT_TRUE(reader().all_nodes().empty());
  EXPECT_TRUE(reader().node_evidence().empty());
  EXPECT_TRUE(reader().sightings_until(2).empty());
  EXPECT_EQ(store().source_state("test").last_seq, std::nullopt)
      << "the source's state is written inside the revision's transaction";
  EXPECT_EQ(commit(frame(2)), 2) << "the rolled-back revision left no gap";
}

TEST_P(BackendContract, RevisionsAreFoundBySeqAndByStamp) {
  commit(map_revision());  // rev 1: no seq, no stamp
  for (std::int64_t seq : {10, 20, 30})
    commit(frame(seq));  // revs 2, 3, 4; stamps 1100, 1200, 1300
  EXPECT_EQ(store().revision_at_seq(9), std::nullopt);
  EXPECT_EQ(store().revision_at_seq(10), 2);
  EXPECT_EQ(store().revision_at_seq(25), 3);
  EXPECT_EQ(store().revision_at_seq(1000), 4);
  EXPECT_EQ(store().revision_at_stamp(1099.5), std::nullopt);
  EXPECT_EQ(store().revision_at_stamp(1100), 2);
  EXPECT_EQ(store().revision_at_stamp(1299.9), 3);
  EXPECT_EQ(store().revision_at_stamp(1e12), 4);
}

TEST_P(BackendContract, TheLastFrameAtARevisionGivesItsSeqAndStamp) {
  commit(map_revision());
  commit(frame(3));
  commit(map_revision());
  EXPECT_EQ(reader().last_frame_at(0), std::nullopt);
  EXPECT_EQ(reader().last_frame_at(1), std::nullopt) << "a map revision is no frame";
  ASSERT_TRUE(reader().last_frame_at(2).has_value());
  EXPECT_EQ(reader().last_frame_at(2)->seq, 3);
  EXPECT_EQ(reader().last_frame_at(2)->stamp, 1030.0);
  ASSERT_TRUE(reader().last_frame_at(3).has_value());
  EXPECT_EQ(reader().last_frame_at(3)->seq, 3) << "the map revision after it";
}

TEST_P(BackendContract, FramesCamerasReadBackInRevisionOrder) {
  RevisionInfo seen = frame(1);
  Camera camera;
  camera.world_T_camera = Eigen::Translation3d(1.5, -2, 1.25) *
                          Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.2, 1, 0.3).normalized());
  camera.intrinsics = {320, 240, 300, 310, 160.5, 119.5};
  camera.near = 0.2;
  camera.far = 3.5;
  seen.camera = camera;
  commit(map_revision());  // rev 1: no camera
  commit(seen);            // rev 2
  commit(frame(2));        // rev 3: a frame without a camera
  seen.seq = 3;
  commit(seen);  // rev 4
  const std::vector<CameraAt> cameras = reader().cameras_between(0, 4);
  ASSERT_EQ(cameras.size(), 2u);
  EXPECT_EQ(cameras[0].rev, 2);
  EXPECT_EQ(cameras[0].frame.seq, 1);
  EXPECT_EQ(cameras[1].rev, 4);
  EXPECT_EQ(cameras[1].frame.seq, 3);
  const Camera& back = cameras[0].camera;
  EXPECT_TRUE(back.world_T_camera.isApprox(camera.world_T_camera, 1e-12));
  EXPECT_EQ(back.intrinsics, camera.intrinsics);
  EXPECT_EQ(back.near, 0.2);
  EXPECT_EQ(back.far, 3.5);
  EXPECT_EQ(reader().cameras_between(2, 3).size(), 0u) << "after 2, up to 3";
  EXPECT_EQ(reader().cameras_between(2, 4).size(), 1u);
}

// ---- nodes at the head

TEST_P(BackendContract, ASpawnedNodeReadsBackAsWrittenWithANewId) {
  Node room;
  room.layer = Layer::kRoom;
  room.name = room.label = "kitchen";
  room.box = box(0, 0, 0, 5, 4, 3);
  Node node = mug();
  commit(map_revision(), [&](RevisionWriter& writer) {
    writer.spawn(room, event(EventKind::kMap));
    node.parent_id = room.id;
    writer.spawn(node, event(EventKind::kSpawn));
  });
  EXPECT_GT(room.id, 0);
  EXPECT_GT(node.id, room.id) << "ids are given in increasing order";
  EXPECT_EQ(reader().get_node(node.id), node);
  EXPECT_EQ(reader().find_node(room.id), room);
  EXPECT_TRUE(reader().has_node(node.id));
  EXPECT_FALSE(reader().has_node(node.id + 1));
  EXPECT_EQ(reader().find_node(node.id + 1), std::nullopt);
  EXPECT_THROW(reader().get_node(node.id + 1), std::out_of_range);
  EXPECT_THAT(reader().live_nodes(), ElementsAre(room, node));
  EXPECT_EQ(store().max_node_id(), node.id);
  EXPECT_THAT(reader().nodes_per_layer(),
              ElementsAre(Pair(Layer::kRoom, 1), Pair(Layer::kObject, 1)));
}

TEST_P(BackendContract, UpdateSightAndRemoveChangeTheHeadAndRecordEvents) {
  Node kept = mug(), gone = mug();
  gone.label = "glass";
  const std::int64_t spawned = commit(frame(1), [&](RevisionWriter& writer) {
    writer.spawn(kept, event(EventKind::kSpawn, "new mug"));
    writer.spawn(gone, event(EventKind::kSpawn, "new glass"));
  });
  const std::int64_t changed = commit(frame(2), [&](RevisionWriter& writer) {
    kept.color = "blue";
    kept.box = box(2, 2, 0, 2.1, 2.1, 0.1);
    writer.update(kept, event(EventKind::kMove, "moved to the floor"));
    writer.remove(gone.id, event(EventKind::kRemove, "not seen for 5 frames"));
  });
  commit(frame(3), [&](RevisionWriter& writer) {
    kept.last_seen_seq = 3;
    kept.observations = 2;
    writer.sight(kept);
  });
  EXPECT_EQ(reader().get_node(kept.id), kept);
  EXPECT_THAT(reader().live_nodes(), ElementsAre(kept));
  ASSERT_EQ(reader().all_nodes().size(), 2u) << "a removed node keeps its history";
  EXPECT_EQ(reader().get_node(gone.id).state, NodeState::kRemoved);
  EXPECT_THAT(reader().events_at(spawned), ElementsAre(Field(&EventRow::reason, "new mug"),
                                                       Field(&EventRow::reason, "new glass")));
  const std::vector<EventRow> events = reader().events_at(changed);
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].kind, "move");
  EXPECT_EQ(events[0].node_id, kept.id);
  EXPECT_EQ(events[0].seq, 2);
  EXPECT_EQ(events[1].kind, "remove");
  EXPECT_EQ(events[1].label, "glass");
  EXPECT_EQ(events[1].reason, "not seen for 5 frames");
  EXPECT_TRUE(reader().events_at(3).empty()) << "a sighting is an observation, not an event";
}

// ---- time travel

TEST_P(BackendContract, APastRevisionShowsEachNodeAsItWasRightAfterIt) {
  Node node = mug();
  commit(frame(1), [&](RevisionWriter& writer) { writer.spawn(node, event(EventKind::kSpawn)); });
  const Node as_spawned = node;
  commit(frame(2), [&](RevisionWriter& writer) {
    node.color = "green";
    node.box = box(3, 3, 0, 3.1, 3.1, 0.1);
    node.last_seen_seq = 2;
    node.observations = 2;
    writer.update(node, event(EventKind::kMove));
  });
  Node other = mug();
  commit(frame(3), [&](RevisionWriter& writer) { writer.spawn(other, event(EventKind::kSpawn)); });
  EXPECT_TRUE(nodes_at(0).empty());
  EXPECT_THAT(nodes_at(1), ElementsAre(Pair(node.id, as_spawned)));
  EXPECT_THAT(nodes_at(2), ElementsAre(Pair(node.id, node)));
  EXPECT_THAT(nodes_at(3), ElementsAre(Pair(node.id, node), Pair(other.id, other))) << "the head";
}

TEST_P(BackendContract, ARemovedNodeIsAbsentAfterItsRemovalAndPresentBefore) {
  Node node = mug();
  commit(frame(1), [&](RevisionWriter& writer) { writer.spawn(node, event(EventKind::kSpawn)); });
  commit(frame(2), [&](RevisionWriter& writer) {
    node.state = NodeState::kUncertain;
    writer.update(node, event(EventKind::kUncertain));
  });
  commit(frame(3),
         [&](RevisionWriter& writer) { writer.remove(node.id, event(EventKind::kRemove)); });
  commit(frame(4));
  EXPECT_EQ(nodes_at(1).at(node.id).state, NodeState::kPersistent);
  EXPECT_EQ(nodes_at(2).at(node.id).state, NodeState::kUncertain);
  EXPECT_TRUE(nodes_at(3).empty());
  EXPECT_TRUE(nodes_at(4).empty());
}

TEST_P(BackendContract, SightingsCountAtTheRevisionTheyWereMadeIn) {
  Node node = mug();
  commit(frame(1), [&](RevisionWriter& writer) {
    writer.spawn(node, event(EventKind::kSpawn));
    writer.add_observation(0, Detection{}, node.id, "spawn", {});
  });
  for (std::int64_t seq : {2, 3}) {
    commit(frame(seq), [&](RevisionWriter& writer) {
      writer.add_observation(1, Detection{}, node.id, "update", {});
      node.last_seen_seq = seq;
      ++node.observations;
      writer.sight(node);
    });
  }
  EXPECT_EQ(nodes_at(1).at(node.id).observations, 1);
  EXPECT_EQ(nodes_at(2).at(node.id).observations, 2);
  EXPECT_EQ(nodes_at(2).at(node.id).last_seen_seq, 2);
  EXPECT_EQ(nodes_at(3).at(node.id), node);
  auto as_pairs = [](const std::vector<Sighting>& sightings) {
    std::vector<std::pair<std::int64_t, std::int64_t>> pairs;  // seq, detection index
    for (const Sighting& s : sightings) pairs.emplace_back(s.seq, s.det_index);
    return pairs;
  };
  EXPECT_THAT(as_pairs(reader().sightings_until(2)), ElementsAre(Pair(1, 0), Pair(2, 1)));
  EXPECT_THAT(as_pairs(reader().sightings_until(3)),
              ElementsAre(Pair(1, 0), Pair(2, 1), Pair(3, 1)));
}

TEST_P(BackendContract, TheLastSightingOfEachNodeIsTheFrameOfItsLastDetectionThen) {
  Node seen = mug(), table;
  table.layer = Layer::kSupport;
  table.label = "table";
  commit(map_revision(),
         [&](RevisionWriter& writer) { writer.spawn(table, event(EventKind::kMap)); });
  commit(frame(1), [&](RevisionWriter& writer) {
    writer.spawn(seen, event(EventKind::kSpawn));
    writer.add_observation(0, Detection{}, seen.id, "spawn", {});
  });
  commit(frame(2));  // not detected
  commit(frame(3), [&](RevisionWriter& writer) {
    writer.add_observation(2, Detection{}, seen.id, "update", {});
  });
  EXPECT_TRUE(reader().last_sightings_at(1).empty()) << "a map node is never detected";
  ASSERT_EQ(reader().last_sightings_at(3).count(seen.id), 1u);
  EXPECT_EQ(reader().last_sightings_at(3).at(seen.id).seq, 1) << "revision 3 is frame seq 2";
  EXPECT_EQ(reader().last_sightings_at(3).at(seen.id).stamp, 1010.0);
  ASSERT_EQ(reader().last_sightings_at(4).size(), 1u);
  EXPECT_EQ(reader().last_sightings_at(4).at(seen.id).seq, 3);
  EXPECT_EQ(reader().last_sightings_at(4).at(seen.id).stamp, 1030.0);
}

TEST_P(BackendContract, PendingDetectionsWaitUntilResolved) {
  Detection seen;
  seen.label = "cup";
  seen.color = "white";
  seen.box = box(0, 0, 0, 0.1, 0.1, 0.1);
  seen.confidence = 0.75;
  std::int64_t pending = 0;
  const std::int64_t rev = commit(frame(1), [&](RevisionWriter& writer) {
    pending = writer.add_observation(0, seen, std::nullopt, "pending", {});
  });
  const std::vector<StoredObservation> waiting = reader().pending_observations();
  ASSERT_EQ(waiting.size(), 1u);
  EXPECT_EQ(waiting[0].id, pending);
  EXPECT_EQ(waiting[0].rev, rev);
  EXPECT_EQ(waiting[0].seq, 1);
  EXPECT_EQ(waiting[0].detection.label, "cup");
  EXPECT_EQ(waiting[0].detection.color, "white");
  EXPECT_EQ(waiting[0].detection.box, seen.box);
  EXPECT_EQ(waiting[0].detection.confidence, 0.75);
  EXPECT_TRUE(reader().pending_observations(rev + 1).empty());
  EXPECT_TRUE(reader().sightings_until(rev).empty()) << "a pending detection has no node";
  Node node = mug();
  commit(frame(2), [&](RevisionWriter& writer) {
    writer.spawn(node, event(EventKind::kSpawn));
    writer.resolve_observation(pending, node.id, "spawn");
  });
  EXPECT_TRUE(reader().pending_observations().empty());
  ASSERT_EQ(reader().sightings_until(2).size(), 1u);
  EXPECT_EQ(reader().sightings_until(2)[0].node_id, node.id);
}

// ---- evidence

TEST_P(BackendContract, NodeEvidenceRoundTrips) {
  Node a = mug(), b = mug();
  commit(frame(1), [&](RevisionWriter& writer) {
    writer.spawn(a, event(EventKind::kSpawn));
    writer.spawn(b, event(EventKind::kSpawn));
  });
  const std::vector<float> unit = {0.6f, 0.8f, 0.0f};
  commit(frame(2), [&](RevisionWriter& writer) {
    writer.set_misses(a.id, 3);
    writer.set_moved_to(a.id, b.id);
    writer.set_sightings(a.id, 1, 2, box(1, 2, 3, 4, 5, 6), 7);
    writer.set_embedding(a.id, "model-x", 4, unit);
    writer.vote(a.id, "mug", "red", std::nullopt);
    writer.vote(a.id, "mug", std::nullopt, "ceramic");
  });
  const std::vector<NodeEvidence> evidence = reader().node_evidence();
  ASSERT_EQ(evidence.size(), 2u);
  const NodeEvidence& e = evidence[0];
  EXPECT_EQ(e.node_id, a.id);
  EXPECT_EQ(e.misses, 3);
  EXPECT_EQ(e.moved_to, b.id);
  EXPECT_EQ(e.box_mean, box(1, 2, 3, 4, 5, 6));
  EXPECT_EQ(e.box_samples, 7);
  EXPECT_EQ(e.first_seen_rev, 1);
  EXPECT_EQ(e.last_seen_rev, 2);
  EXPECT_EQ(e.embedding_model, "model-x");
  EXPECT_EQ(e.embedding_count, 4);
  EXPECT_EQ(e.embedding, unit);
  std::map<std::pair<std::string, std::string>, std::int64_t> votes;
  for (const NodeEvidence::Vote& vote : e.votes) {
    votes[{vote.attribute, vote.value}] = vote.votes;
    EXPECT_EQ(vote.last_rev, 2);
  }
  EXPECT_THAT(votes, ElementsAre(Pair(Pair("color", "red"), 1), Pair(Pair("label", "mug"), 2),
                                 Pair(Pair("material", "ceramic"), 1)));
  const NodeEvidence& none = evidence[1];
  EXPECT_EQ(none.node_id, b.id);
  EXPECT_EQ(none.misses, 0);
  EXPECT_EQ(none.moved_to, std::nullopt);
  EXPECT_EQ(none.box_mean, std::nullopt);
  EXPECT_EQ(none.first_seen_rev, std::nullopt);
  EXPECT_TRUE(none.embedding_model.empty() && none.embedding.empty() && none.votes.empty());

  commit(frame(3), [&](RevisionWriter& writer) {
    writer.set_moved_to(a.id, std::nullopt);
    writer.set_embedding(a.id, "model-y", 5, std::vector<float>{1.0f, 0.0f, 0.0f});
  });
  const NodeEvidence after = reader().node_evidence()[0];
  EXPECT_EQ(after.moved_to, std::nullopt);
  EXPECT_EQ(after.embedding_model, "model-y") << "one embedding per node, replaced";
  EXPECT_EQ(after.embedding_count, 5);
  EXPECT_EQ(reader().get_node(a.id), a) << "evidence makes no new version of the state";
}

// ---- stream state

TEST_P(BackendContract, SourcesKeepTheirStateAndModes) {
  EXPECT_EQ(store().database_mode(), Mode::kExploration);
  const SourceState unseen = store().source_state("left");
  EXPECT_EQ(unseen.last_seq, std::nullopt);
  EXPECT_EQ(unseen.mode, Mode::kExploration);
  store().save_source_state("right", {7, Mode::kTracking});
  store().save_source_state("left", {3, Mode::kExploration});
  store().save_source_state("left", {4, Mode::kExploration});
  EXPECT_EQ(store().source_state("left").last_seq, 4);
  EXPECT_EQ(store().source_state("right").mode, Mode::kTracking);
  EXPECT_THAT(store().source_modes(),
              ElementsAre(Pair("left", Mode::kExploration), Pair("right", Mode::kTracking)));
  store().set_every_mode(Mode::kTracking);
  EXPECT_EQ(store().database_mode(), Mode::kTracking);
  EXPECT_THAT(store().source_modes(),
              ElementsAre(Pair("left", Mode::kTracking), Pair("right", Mode::kTracking)));
  EXPECT_EQ(store().source_state("left").last_seq, 4) << "a mode change keeps the seq";
  EXPECT_EQ(store().source_state("new").mode, Mode::kTracking) << "starts in the database's";
}

TEST_P(BackendContract, DeadLettersKeepTheirBytesExactly) {
  using namespace std::string_literals;
  const std::string line = "{\"seq\": \xff\xfe, \"label\": \"a\0b\"}\n"s;
  ASSERT_NE(line.find('\0'), std::string::npos) << "the NUL byte is in";
  store().record_dead_letter({"frames.jsonl", 12, line, "seq", "line 12: seq: not a number"});
  store().record_dead_letter({"-", 13, "", std::nullopt, "line 13: empty line"});
  const std::vector<StoredDeadLetter> letters = store().dead_letters();
  ASSERT_EQ(letters.size(), 2u);
  EXPECT_EQ(letters[0].input, "frames.jsonl");
  EXPECT_EQ(letters[0].line_no, 12);
  EXPECT_EQ(letters[0].line, line);
  EXPECT_EQ(letters[0].field, "seq");
  EXPECT_EQ(letters[0].error, "line 12: seq: not a number");
  EXPECT_GT(letters[0].received_at, 1.7e9) << "Unix seconds";
  EXPECT_EQ(letters[1].line, "");
  EXPECT_EQ(letters[1].field, std::nullopt);
  EXPECT_EQ(store().head_revision(), 0) << "a dead letter changes no scene data";
}

// A replayed file's rejected lines are not stored twice; a long line keeps its first 1 MiB and
// says how long it was.
TEST_P(BackendContract, DeadLettersAreBoundedAndRecordedOnce) {
  EXPECT_TRUE(store().record_dead_letter({"a.jsonl", 3, "{bad", std::nullopt, "line 3: bad"}));
  EXPECT_FALSE(store().record_dead_letter({"a.jsonl", 3, "{bad", std::nullopt, "line 3: bad"}));
  EXPECT_TRUE(store().record_dead_letter({"a.jsonl", 3, "{other", std::nullopt, "line 3: bad"}))
      << "another line at the same place: the file changed";
  EXPECT_TRUE(store().record_dead_letter({"b.jsonl", 3, "{bad", std::nullopt, "line 3: bad"}));
  const std::string huge(kMaxDeadLetterBytes + 10, 'x');
  EXPECT_TRUE(store().record_dead_letter({"a.jsonl", 4, huge, std::nullopt, "line 4: long"}));
  EXPECT_TRUE(store().record_dead_letter(
      {"a.jsonl", 5, std::string_view(huge).substr(0, 4096), std::nullopt, "line 5", 70 << 20}));
  const std::vector<StoredDeadLetter> letters = store().dead_letters();
  ASSERT_EQ(letters.size(), 5u);
  EXPECT_EQ(letters[0].line_bytes, 4);
  EXPECT_EQ(letters[3].line.size(), kMaxDeadLetterBytes);
  EXPECT_EQ(letters[3].line_bytes, static_cast<std::int64_t>(kMaxDeadLetterBytes + 10));
  EXPECT_EQ(letters[4].line.size(), 4096u);
  EXPECT_EQ(letters[4].line_bytes, 70 << 20);
}

TEST_P(BackendContract, InputPositionsAreKeptPerInput) {
  EXPECT_EQ(store().input_position("frames.jsonl"), std::nullopt);
  store().save_input_position({"frames.jsonl", 2049, 131, 4096, 40});
  store().save_input_position({"other.jsonl", 1, 2, 3, 4});
  store().save_input_position({"frames.jsonl", 2049, 177, 512, 5});  // rotated: a new file
  const std::optional<InputPosition> position = store().input_position("frames.jsonl");
  ASSERT_TRUE(position.has_value());
  EXPECT_EQ(position->input, "frames.jsonl");
  EXPECT_EQ(position->device, 2049);
  EXPECT_EQ(position->inode, 177);
  EXPECT_EQ(position->offset, 512);
  EXPECT_EQ(position->line_no, 5);
  EXPECT_EQ(store().input_position("other.jsonl")->offset, 3);
}

}  // namespace
}  // namespace lost3dsg
