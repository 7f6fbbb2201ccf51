// The metrics of docs/evaluation.md on hand-made runs whose scores are known.
#include <gtest/gtest.h>

#include "eval/metrics.h"

namespace lost3dsg::sim {
namespace {

using nlohmann::json;

Box at(double x, double y) { return Box{{x, y, 0.7}, {x + 0.1, y + 0.1, 0.8}}; }

NodeSnapshot node(std::int64_t id, const Box& box,
                  std::vector<std::pair<std::int64_t, int>> provenance) {
  NodeSnapshot n;
  n.id = id;
  n.box = box;
  n.provenance = std::move(provenance);
  return n;
}

// Two cups; cup-1 moves at seq 2 (seen at 2, 3), cup-2 is removed at seq 4 (seen at 4).
Truth two_cups() {
  Truth t;
  t.scenario = "hand";
  t.objects = {{"cup-1", "cup", false, "", "", ""}, {"cup-2", "cup", false, "", "", ""}};
  t.events = {{0, EventKind::kPlace, "cup-1", at(1, 1), std::vector<std::int64_t>{0}, {}, {}, {}},
              {0, EventKind::kPlace, "cup-2", at(3, 1), std::vector<std::int64_t>{0}, {}, {}, {}},
              {2, EventKind::kMove, "cup-1", at(2, 2), std::vector<std::int64_t>{2, 3}, {}, {}, {}},
              {4, EventKind::kRemove, "cup-2", at(3, 1), std::vector<std::int64_t>{4}, {}, {}, {}}};
  return t;
}

// Detections: cup-1 as (seq, 0), cup-2 as (seq, 1) while present.
DetectionTruths tags() {
  DetectionTruths d;
  for (std::int64_t seq = 0; seq <= 4; ++seq) d[{seq, 0}] = "cup-1";
  for (std::int64_t seq = 0; seq <= 3; ++seq) d[{seq, 1}] = "cup-2";
  return d;
}

// The ideal engine: one node per cup, moved in place, removed when seen gone.
RunRecord ideal() {
  RunRecord run;
  run.detections = tags();
  std::vector<std::pair<std::int64_t, int>> p1, p2;
  for (std::int64_t seq = 0; seq <= 4; ++seq) {
    p1.push_back({seq, 0});
    if (seq <= 3) p2.push_back({seq, 1});
    SceneSnapshot s;
    s.nodes.push_back(node(10, seq >= 2 ? at(2, 2) : at(1, 1), p1));
    if (seq < 4) s.nodes.push_back(node(11, at(3, 1), p2));
    run.live[seq] = s;
  }
  run.history = {{1, run.live[1]}, {4, run.live[4]}};
  return run;
}

TEST(Metrics, IdealRunScoresOne) {
  const Report r = evaluate(two_cups(), ideal());
  EXPECT_EQ(r.detections.hit, 2);
  EXPECT_EQ(r.detections.total, 2);
  EXPECT_EQ(r.deletions.hit, 1);
  EXPECT_EQ(r.deletions.total, 1);
  EXPECT_EQ(r.updates.hit, 1);
  EXPECT_EQ(r.updates_same_id.hit, 1);
  EXPECT_EQ(r.final.tp, 1);
  EXPECT_EQ(r.final.fp, 0);
  EXPECT_EQ(r.final.fn, 0);
  EXPECT_DOUBLE_EQ(r.final.f1, 1.0);
  EXPECT_DOUBLE_EQ(r.history_f1, 1.0);
  EXPECT_EQ(r.history_consistent, 2);
}

TEST(Metrics, DeleteAndRespawnLosesTheIdentityOnly) {
  RunRecord run = ideal();
  for (std::int64_t seq = 2; seq <= 4; ++seq) {
    run.live[seq].nodes[0].id = 12;  // a new node at the new place, the old one gone
    std::erase_if(run.live[seq].nodes[0].provenance, [](auto& p) { return p.first < 2; });
  }
  const Report r = evaluate(two_cups(), run);
  EXPECT_EQ(r.updates.hit, 1);
  EXPECT_EQ(r.updates_same_id.hit, 0);
  EXPECT_EQ(r.updates_same_id.total, 1);
}

TEST(Metrics, StaleAndDuplicateNodesAreFalsePositives) {
  RunRecord run = ideal();
  // The removed cup's node stays, and the moved cup keeps a stale twin at its old place.
  run.live[4].nodes.push_back(node(11, at(3, 1), {{0, 1}, {1, 1}}));
  run.live[4].nodes.push_back(node(13, at(1, 1), {{1, 0}}));
  const Report r = evaluate(two_cups(), run);
  EXPECT_EQ(r.deletions.hit, 0);
  EXPECT_EQ(r.final.tp, 1);
  EXPECT_EQ(r.final.fp, 2);
  // Two live nodes of cup-1 at the end: the update is not "exactly one".
  EXPECT_EQ(r.updates.hit, 0);
  EXPECT_EQ(r.history_consistent, 1);  // the exported history no longer equals the live run
}

TEST(Metrics, NodeTruthIsTheMajorityWithTiesToTheEarliest) {
  RunRecord run = ideal();
  // Node 10 also absorbed one detection of cup-2: still cup-1 (3 of 4, then 5 of 6).
  run.live[4].nodes[0].provenance.push_back({0, 1});
  // A tie of one each, cup-2 seen first: the node is cup-2's, not a true positive for cup-1.
  run.live[4].nodes.push_back(node(9, at(2, 2), {{0, 1}, {1, 0}}));
  const Report r = evaluate(two_cups(), run);
  EXPECT_EQ(r.final.tp, 1);
  EXPECT_EQ(r.final.fp, 1);  // node 9, cup-2's, which is gone
  EXPECT_EQ(r.deletions.hit, 0);
}

TEST(Metrics, PhantomsCountMapSurfacesDoNot) {
  RunRecord run = ideal();
  run.live[4].nodes.push_back(node(20, at(5, 5), {{4, 7}}));  // a false detection's node
  NodeSnapshot map_table = node(21, Box{{0, 0, 0}, {1, 1, 0.7}}, {});
  map_table.support = true;
  run.live[4].nodes.push_back(map_table);
  const Report r = evaluate(two_cups(), run);
  EXPECT_EQ(r.final.fp, 1);
}

TEST(Metrics, LosingAnUnmovedObjectIsAFalseDeletion) {
  RunRecord run = ideal();
  EXPECT_EQ(evaluate(two_cups(), run).false_deletions, 0);
  // cup-2 (present and unmoved until seq 4) has no node at seq 1, and again at seq 2.
  std::erase_if(run.live[1].nodes, [](const NodeSnapshot& n) { return n.id == 11; });
  const Report r = evaluate(two_cups(), run);
  EXPECT_EQ(r.false_deletions, 1);  // lost at 1; at 2 it had no node to lose
}

TEST(Metrics, EventsNeverInViewAreNotCounted) {
  Truth truth = two_cups();
  truth.events[3].in_view_seqs = std::vector<std::int64_t>{};
  truth.events[2].in_view_seqs.reset();
  const Report r = evaluate(truth, ideal());
  EXPECT_EQ(r.deletions.total, 0);
  EXPECT_EQ(r.updates.total, 0);
}

TEST(Metrics, UndetectedObjectsAreNotFalseNegatives) {
  RunRecord run = ideal();
  run.detections.clear();
  for (auto& [seq, scene] : run.live) scene.nodes.clear();
  const Report r = evaluate(two_cups(), run);
  EXPECT_EQ(r.detections.total, 0);
  EXPECT_EQ(r.final.fn, 0);
  EXPECT_DOUBLE_EQ(r.final.f1, 1.0);
}

// Two red apples side by side, one with a leaf on the stem, one with a bite taken out (issue
// #19), seen together in 34 frames: detection 0 is the leaf apple, detection 1 the bitten one.
Truth two_apples() {
  Truth t;
  t.scenario = "apples";
  t.objects = {{"apple-1", "apple", false, "red", "organic", "a red apple with a leaf on the stem"},
               {"apple-2", "apple", false, "red", "organic", "a red apple with a bite taken out"}};
  t.events = {
      {0, EventKind::kPlace, "apple-1", at(1, 1), std::vector<std::int64_t>{0}, {}, {}, {}},
      {0, EventKind::kPlace, "apple-2", at(1.2, 1), std::vector<std::int64_t>{0}, {}, {}, {}}};
  return t;
}

// Two nodes at the apples' places that take either apple's detection, alternating (`swapped`)
// or each always its own.
RunRecord apple_run(bool swapped) {
  RunRecord run;
  std::vector<std::pair<std::int64_t, int>> first, second;
  for (std::int64_t seq = 0; seq < 34; ++seq) {
    run.detections[{seq, 0}] = "apple-1";
    run.detections[{seq, 1}] = "apple-2";
    const bool flip = swapped && seq % 2 == 1;
    first.push_back({seq, flip ? 1 : 0});
    second.push_back({seq, flip ? 0 : 1});
    run.live[seq].nodes = {node(10, at(1, 1), first), node(11, at(1.2, 1), second)};
  }
  return run;
}

TEST(Metrics, ANodeThatFlipFlopsBetweenLookAlikesIsImpureThoughF1IsPerfect) {
  const Report flip_flop = evaluate(two_apples(), apple_run(true));
  // Premise: each node's truth is its own apple (a 17-17 tie, to the earliest), so F1 is 1.
  ASSERT_EQ(flip_flop.final.tp, 2);
  ASSERT_DOUBLE_EQ(flip_flop.final.f1, 1.0);
  // Both nodes: 17 of 34 observations their apple's; node 10 is the first of the lowest.
  EXPECT_EQ(flip_flop.identity_purity, (Purity{2, 0.5, 0.5, 2, 10}));
  EXPECT_EQ(evaluate(two_apples(), apple_run(false)).identity_purity, (Purity{2, 1.0, 1.0, 0, 10}));
  const json j = to_json(flip_flop, two_apples());
  EXPECT_EQ(j["identity_purity"]["below_target"], 2);
  EXPECT_EQ(j["identity_purity"]["nodes"], 2);
}

TEST(Metrics, PurityCountsFalseDetectionsAndSkipsSmallNodesAndPhantoms) {
  RunRecord run = apple_run(false);
  // Node 10 absorbs two false detections (36 observations, 34 its apple's): below 0.98.
  run.live[33].nodes[0].provenance.push_back({33, 5});
  run.live[33].nodes[0].provenance.push_back({32, 5});
  run.live[33].nodes.push_back(node(12, at(3, 3), {{0, 0}, {1, 1}}));  // 2 observations
  run.live[33].nodes.push_back(node(13, at(4, 4), {{0, 6}, {1, 6}, {2, 6}, {3, 6}, {4, 6}}));
  const Purity p = evaluate(two_apples(), run).identity_purity;
  EXPECT_EQ(p.nodes, 2);
  EXPECT_NEAR(p.min, 34.0 / 36, 1e-12);
  EXPECT_EQ(p.worst, 10);
  EXPECT_NEAR(p.pooled, 68.0 / 70, 1e-12);
  EXPECT_EQ(p.below_target, 1);
}

TEST(Metrics, ObjectsAreFoundWhenANodeIsAtTheirPlaceWithinThreeFrames) {
  EXPECT_EQ(evaluate(two_cups(), ideal()).found_within_3_frames.hit, 2);
  RunRecord late = ideal();
  // cup-2's node appears only at seq 3, the fourth frame after its first detection at seq 0.
  for (std::int64_t seq = 0; seq <= 2; ++seq) late.live[seq].nodes.pop_back();
  const Count found = evaluate(two_cups(), late).found_within_3_frames;
  EXPECT_EQ(found.hit, 1);
  EXPECT_EQ(found.total, 2);
}

TEST(Metrics, FromAClearViewAnObjectIsJudgedFromThatFrameNotFromAGlimpse) {
  Truth truth = two_cups();
  RunRecord late = ideal();
  // cup-2 was glimpsed at seq 0 and got its node at seq 3; it was in clear view from seq 2.
  for (std::int64_t seq = 0; seq <= 2; ++seq) late.live[seq].nodes.pop_back();
  EXPECT_EQ(evaluate(truth, late).found_within_3_clear.total, 0) << "no clear_seq: not judged";
  truth.events[1].clear_seq = 2;
  const Report r = evaluate(truth, late);
  EXPECT_EQ(r.found_within_3_frames.hit, 1) << "from the glimpse: late";
  EXPECT_EQ(r.found_within_3_clear.hit, 1) << "from the clear view: in time";
  EXPECT_EQ(r.found_within_3_clear.total, 1);
  truth.events[1].clear_seq = 0;
  EXPECT_EQ(evaluate(truth, late).found_within_3_clear.hit, 0);
}

TEST(Metrics, AnObjectHiddenWhereItStandsIsKeptWhenItsNodeSurvivesTheFrame) {
  Truth truth = two_cups();
  truth.events[1].occluded_seqs = std::vector<std::int64_t>{1, 2, 3};  // cup-2, hidden
  EXPECT_EQ(evaluate(truth, ideal()).kept_while_occluded.hit, 3);
  EXPECT_EQ(evaluate(truth, ideal()).kept_while_occluded.total, 3);
  RunRecord pruned = ideal();
  pruned.live[2].nodes.pop_back();  // cup-2's node is gone at seq 2, back at seq 3
  const Count kept = evaluate(truth, pruned).kept_while_occluded;
  EXPECT_EQ(kept.hit, 1);    // seq 1; seq 3 had no node just before, so it is not judged
  EXPECT_EQ(kept.total, 2);  // seqs 1 and 2
}

TEST(Metrics, SampleSeqsAreEvenAndEndAtTheLast) {
  EXPECT_EQ(sample_seqs({1, 2, 3, 4, 5, 6, 7, 8, 9, 10}, 4),
            (std::vector<std::int64_t>{2, 5, 7, 10}));
  EXPECT_EQ(sample_seqs({4, 9}, 16), (std::vector<std::int64_t>{4, 9}));
  EXPECT_TRUE(sample_seqs({4, 9}, 0).empty());
}

TEST(SnapshotFromExport, ReadsEveryPlaceOfTheSceneFormat) {
  const json object = {{"id", 31},
                       {"min", {0, 0, 0}},
                       {"max", {1, 1, 1}},
                       {"state", "persistent"},
                       {"provenance", {{3, 0}, {4, 1}}}};
  json uncertain = object;
  uncertain["id"] = 40;
  uncertain["state"] = "uncertain";
  json surface = object;
  surface["id"] = 12;
  surface["provenance"] = json::array();
  surface["objects"] = {object};
  json loose = object;
  loose["id"] = 5;
  const json scene = {
      {"format", "lost3dsg.scene/1"},
      {"rooms", {{{"name", "kitchen"}, {"surfaces", {surface}}, {"objects", {loose}}}}},
      {"unplaced", json::array()},
      {"uncertain", {uncertain}}};
  const SceneSnapshot s = snapshot_from_export(scene);
  ASSERT_EQ(s.nodes.size(), 4u);
  EXPECT_EQ(s.nodes[0].id, 5);
  EXPECT_EQ(s.nodes[1].id, 12);
  EXPECT_TRUE(s.nodes[1].support);
  EXPECT_EQ(s.nodes[2].id, 31);
  EXPECT_EQ(s.nodes[2].provenance.size(), 2u);
  EXPECT_TRUE(s.nodes[3].uncertain);

  json broken = scene;
  broken["uncertain"][0].erase("provenance");
  EXPECT_THROW(
      {
        try {
          snapshot_from_export(broken);
        } catch (const std::invalid_argument& e) {
          EXPECT_STREQ(e.what(), "scene export: uncertain[0].provenance is missing");
          throw;
        }
      },
      std::invalid_argument);
}

}  // namespace
}  // namespace lost3dsg::sim
