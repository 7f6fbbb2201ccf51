// The query engine (query/executor.h) on a database written revision by revision through the
// engine's RevisionWriter, so that every kind of event (move, uncertain, recover, remove) is
// present whatever the scene update decides: time travel, history and audit answers, both
// access paths, the phrase scorer, and that answering never writes.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/store/scene_graph.h"
#include "engine/store/store.h"
#include "query/executor.h"
#include "query/format.h"
#include "query/parser.h"
#include "query/planner.h"
#include "tests/support/scene_writing.h"
#include "tests/support/test_support.h"

namespace lost3dsg::query {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

using testing::box;
using testing::frame;

EventRecord event(lost3dsg::EventKind kind, const std::string& reason,
                  std::optional<std::int64_t> observation = std::nullopt,
                  nlohmann::json details = nullptr) {
  return {kind, reason, observation, std::move(details)};
}

Detection detection_of(const Node& node) {
  Detection detection;
  detection.label = node.label;
  detection.color = node.color;
  detection.material = node.material;
  detection.description = node.description;
  detection.box = node.box;
  return detection;
}

//! rev 1 map: kitchen, kitchen table.  rev 2 (seq 1): hammer, tape roll and mug on the table.
//! rev 3 (seq 2): the hammer moves to the floor.  rev 4 (seq 3): the hammer is uncertain.
//! rev 5 (seq 4): the tape roll is removed.  rev 6 (seq 5): the hammer is recovered.
class ScriptedScene : public ::testing::Test {
 protected:
  void SetUp() override {
    Store store = Store::open(path(), OpenMode::kCreate);
    Node kitchen, table;
    {
      RevisionInfo map;
      map.kind = "map";
      RevisionWriter writer(store, map);
      kitchen.layer = Layer::kRoom;
      kitchen.name = kitchen.label = "kitchen";
      kitchen.box = box(0, 0, 0, 5, 4, 3);
      writer.spawn(kitchen, event(lost3dsg::EventKind::kMap, "room added by the map"));
      table.layer = Layer::kSupport;
      table.name = "kitchen table";
      table.label = "table";
      table.parent_id = kitchen.id;
      table.box = box(1, 1, 0, 2, 2, 0.75);
      writer.spawn(table, event(lost3dsg::EventKind::kMap, "surface added by the map"));
      writer.commit();
    }
    hammer_.label = "hammer";
    hammer_.color = "red and brown";
    hammer_.material = "wood and metal";
    hammer_.description = "hammer with a red wooden handle";
    hammer_.box = box(1.2, 1.2, 0.75, 1.4, 1.3, 0.8);
    hammer_.parent_id = table.id;
    tape_.label = "tape roll";
    tape_.color = "brown";
    tape_.material = "plastic";
    tape_.description = "roll of brown packing tape";
    tape_.box = box(1.6, 1.6, 0.75, 1.7, 1.7, 0.8);
    tape_.parent_id = table.id;
    Node mug;
    mug.label = "mug";
    mug.color = "blue";
    mug.material = "ceramic";
    mug.box = box(1.5, 1.2, 0.75, 1.6, 1.3, 0.85);
    mug.parent_id = table.id;
    {
      RevisionWriter writer(store, frame(1));
      int index = 0;
      for (Node* node : {&hammer_, &tape_, &mug}) {
        const std::int64_t observation =
            writer.add_observation(index++, detection_of(*node), std::nullopt, "spawn", {});
        writer.spawn(*node,
                     event(lost3dsg::EventKind::kSpawn, "no live node like it", observation));
        writer.resolve_observation(observation, node->id, "spawn");
      }
      writer.commit();
    }
    {
      RevisionWriter writer(store, frame(2));
      hammer_.box = box(3.0, 3.0, 0.0, 3.2, 3.1, 0.05);
      hammer_.parent_id = kitchen.id;
      const std::int64_t observation = writer.add_observation(0, detection_of(hammer_), hammer_.id,
                                                              "move", {0.86, 1.0, 0.93, 1.0, 0.71});
      writer.update(hammer_,
                    event(lost3dsg::EventKind::kMove, "moved 2.40 m: same identity, new place",
                          observation, {{"distance", 2.4}}));
      writer.commit();
    }
    {
      RevisionWriter writer(store, frame(3));
      hammer_.state = NodeState::kUncertain;
      writer.update(hammer_,
                    event(lost3dsg::EventKind::kUncertain, "identity conflict with a new hammer",
                          std::nullopt, {{"lsf", 0.79}}));
      writer.commit();
    }
    {
      RevisionWriter writer(store, frame(4));
      writer.remove(tape_.id, event(lost3dsg::EventKind::kRemove,
                                    "in view at rev 5, not detected for 3 frames", std::nullopt,
                                    {{"misses", 3}}));
      writer.commit();
    }
    {
      RevisionWriter writer(store, frame(5));
      hammer_.state = NodeState::kPersistent;
      writer.update(hammer_, event(lost3dsg::EventKind::kRecover, "seen again where it was"));
      writer.commit();
    }
    store_ = std::make_unique<Store>(Store::open(path(), OpenMode::kReadOnly));
    engine_ = std::make_unique<QueryEngine>(*store_, scorer_);
  }

  std::filesystem::path path() const { return dir_ / "scene.db"; }

  Answer ask(const std::string& text, QueryOptions options = {}) {
    return engine_->ask(text, options);
  }

  //! Ids of the results of `text`.
  std::vector<std::int64_t> ids(const std::string& text) {
    std::vector<std::int64_t> out;
    for (const NodeHit& hit : ask(text).results) out.push_back(hit.id);
    return out;
  }

  testing::TempDir dir_;
  Node hammer_, tape_;
  LexicalScorer scorer_;
  std::unique_ptr<Store> store_;
  std::unique_ptr<QueryEngine> engine_;
};

TEST_F(ScriptedScene, WhereIsAnswersWithThePlaceAndTheRevision) {
  Answer answer = ask("where is the red hammer");
  EXPECT_EQ(answer.revision.revision, 6);
  EXPECT_EQ(answer.revision.seq, 5);
  ASSERT_EQ(answer.results.size(), 1u);
  const NodeHit& hit = answer.results[0];
  EXPECT_EQ(hit.id, hammer_.id);
  EXPECT_EQ(hit.state, "persistent");
  EXPECT_DOUBLE_EQ(hit.score, 1.0);
  ASSERT_TRUE(hit.room);
  EXPECT_EQ(hit.room->display(), "kitchen");
  EXPECT_FALSE(hit.surface) << "on the floor since revision 3";
  EXPECT_DOUBLE_EQ(hit.box.min.x(), 3.0);

  answer = ask("where was the hammer at revision 2");
  ASSERT_EQ(answer.results.size(), 1u);
  ASSERT_TRUE(answer.results[0].surface);
  EXPECT_EQ(answer.results[0].surface->display(), "kitchen table");
  EXPECT_DOUBLE_EQ(answer.results[0].box.min.x(), 1.2);
}

TEST_F(ScriptedScene, NodeAtGivesOneNodeAsItWasAtARevision) {
  std::optional<NodeHit> hammer = engine_->node_at(hammer_.id, 2);
  ASSERT_TRUE(hammer);
  EXPECT_EQ(hammer->label, "hammer");
  EXPECT_EQ(hammer->layer, "object");
  EXPECT_EQ(hammer->state, "persistent");
  EXPECT_DOUBLE_EQ(hammer->box.min.x(), 1.2);
  ASSERT_TRUE(hammer->surface);
  EXPECT_EQ(hammer->surface->display(), "kitchen table");
  ASSERT_TRUE(hammer->room);
  EXPECT_EQ(hammer->room->display(), "kitchen");

  hammer = engine_->node_at(hammer_.id, 4);
  ASSERT_TRUE(hammer);
  EXPECT_EQ(hammer->state, "uncertain");
  EXPECT_DOUBLE_EQ(hammer->box.min.x(), 3.0);
  EXPECT_FALSE(hammer->surface) << "on the floor since revision 3";
  EXPECT_EQ(engine_->node_at(hammer_.id, 6)->state, "persistent") << "the head";

  EXPECT_TRUE(engine_->node_at(tape_.id, 4)) << "removed at revision 5";
  EXPECT_FALSE(engine_->node_at(tape_.id, 5));
  EXPECT_FALSE(engine_->node_at(hammer_.id, 1)) << "spawned at revision 2";
  EXPECT_FALSE(engine_->node_at(999, 6)) << "no such node";
}

TEST_F(ScriptedScene, TimeTravelSeesStatesThatNoLongerHold) {
  EXPECT_THAT(ids("list uncertain objects"), ElementsAre());
  EXPECT_THAT(ids("list uncertain objects at revision 4"), ElementsAre(hammer_.id));
  EXPECT_THAT(ids("list uncertain objects at seq 3"), ElementsAre(hammer_.id));
  const Answer gone = ask("where is the tape");
  ASSERT_EQ(gone.results.size(), 1u);
  EXPECT_EQ(gone.results[0].state, "removed") << "answered with its removal";
  EXPECT_THAT(ids("where is the tape at seq 3"), ElementsAre(tape_.id));
  EXPECT_THAT(ids("where is the tape at time 1035"), ElementsAre(tape_.id));  // seq 3's stamp + 5
  EXPECT_EQ(ids("what is on the kitchen table at revision 2").size(), 3u);
  EXPECT_EQ(ids("what is on the kitchen table").size(), 1u);  // the mug alone
  QueryOptions options;
  options.now = 1060;  // "30 seconds ago" is 1030: seq 3
  EXPECT_EQ(ask("list objects 30 seconds ago", options).revision.revision, 4);
  EXPECT_EQ(ask("list objects at head").revision.revision, 6);
  options.at = TimeRef{TimeRef::Kind::kSeq, 1, 0, {}, {}};
  EXPECT_EQ(ask("list objects", options).revision.revision, 2);
  EXPECT_EQ(ask("list objects at revision 3", options).revision.revision, 3)
      << "the query's own time clause wins over the default";
}

TEST_F(ScriptedScene, TimesThatDoNotResolveAreQueryErrorsPointingAtTheClause) {
  try {
    ask("list objects at revision 7");
    FAIL() << "revision 7 does not exist";
  } catch (const QueryError& error) {
    EXPECT_THAT(error.what(), HasSubstr("revisions 0..6"));
    EXPECT_EQ(error.span().offset, 13u);
  }
  EXPECT_THROW(ask("list objects at seq 0"), QueryError);
  EXPECT_THROW(ask("list objects at time 5"), QueryError);
  EXPECT_EQ(ask("list objects at revision 0").results.size(), 0u);
  EXPECT_EQ(ask("changes since time 5").since->revision, 0) << "before the first frame: 0";
}

TEST_F(ScriptedScene, HistoryShowsEveryVersionWithWhereWhenAndWhy) {
  const Answer answer = ask("history of the hammer");
  ASSERT_EQ(answer.histories.size(), 1u);
  const NodeHistory& history = answer.histories[0];
  ASSERT_EQ(history.steps.size(), 4u);
  EXPECT_EQ(history.steps[0].rev, 2);
  EXPECT_EQ(history.steps[0].until_rev, 3);
  ASSERT_TRUE(history.steps[0].surface);
  EXPECT_EQ(history.steps[0].surface->display(), "kitchen table");
  ASSERT_EQ(history.steps[0].events.size(), 1u);
  EXPECT_EQ(history.steps[0].events[0].kind, "spawn");
  ASSERT_TRUE(history.steps[0].events[0].observation);
  EXPECT_EQ(history.steps[0].events[0].observation->decision, "spawn");

  const HistoryStep& moved = history.steps[1];
  EXPECT_EQ(moved.rev, 3);
  EXPECT_EQ(moved.seq, 2);
  EXPECT_FALSE(moved.surface);
  ASSERT_EQ(moved.events.size(), 1u);
  EXPECT_EQ(moved.events[0].kind, "move");
  EXPECT_EQ(moved.events[0].details["distance"], 2.4);
  ASSERT_TRUE(moved.events[0].observation);
  EXPECT_EQ(moved.events[0].observation->score, 0.86);
  EXPECT_EQ(moved.events[0].observation->s_description, 0.71);

  EXPECT_EQ(history.steps[2].state, "uncertain");
  EXPECT_EQ(history.steps[3].state, "persistent");
  EXPECT_FALSE(history.steps[3].until_rev);
  EXPECT_EQ(history.steps[3].events[0].kind, "recover");

  // Up to revision 3 only: two steps, the second still holding then.
  const Answer earlier = ask("history of the hammer at revision 3");
  ASSERT_EQ(earlier.histories.size(), 1u);
  ASSERT_EQ(earlier.histories[0].steps.size(), 2u);
  EXPECT_FALSE(earlier.histories[0].steps[1].until_rev);
}

TEST_F(ScriptedScene, HistoryOfARemovedNodeEndsWithItsRemoval) {
  const Answer answer = ask("history of the tape");
  ASSERT_EQ(answer.histories.size(), 1u);
  EXPECT_EQ(answer.histories[0].node.state, "removed");
  const std::vector<HistoryStep>& steps = answer.histories[0].steps;
  ASSERT_EQ(steps.size(), 2u);
  EXPECT_EQ(steps[0].until_rev, 5);
  EXPECT_EQ(steps[1].rev, 5);
  EXPECT_EQ(steps[1].state, "removed");
  EXPECT_FALSE(steps[1].box);
  ASSERT_EQ(steps[1].events.size(), 1u);
  EXPECT_EQ(steps[1].events[0].reason, "in view at rev 5, not detected for 3 frames");
}

TEST_F(ScriptedScene, WhyGivesTheReasonsAndFigures) {
  Answer answer = ask("why was the tape removed");
  ASSERT_EQ(answer.audits.size(), 1u);
  EXPECT_EQ(answer.audits[0].node.id, tape_.id);
  ASSERT_EQ(answer.audits[0].events.size(), 1u);
  EXPECT_EQ(answer.audits[0].events[0].details["misses"], 3);

  answer = ask("why is the hammer uncertain");
  ASSERT_EQ(answer.audits.size(), 1u);
  EXPECT_EQ(answer.audits[0].events[0].reason, "identity conflict with a new hammer");
  EXPECT_EQ(answer.audits[0].node.state, "persistent") << "recovered since";

  answer = ask("why was the mug removed");
  EXPECT_TRUE(answer.audits.empty());
  ASSERT_EQ(answer.notes.size(), 1u);
  EXPECT_THAT(answer.notes[0], HasSubstr("none had a remove event"));
  EXPECT_TRUE(answer.unmatched.empty());

  EXPECT_TRUE(ask("why was the tape removed at revision 4").audits.empty());
  const std::string table = to_table(ask("why did the hammer move"));
  EXPECT_THAT(table, HasSubstr("moved 2.40 m"));
  EXPECT_THAT(table, HasSubstr("LSF 0.860 (label 1.000, colour 0.930, material 1.000, "
                               "description 0.710)"));
}

TEST_F(ScriptedScene, ARemovedObjectIsAnsweredWithItsRemovalAfterLiveMatches) {
  Answer answer = ask("where is the tape roll");
  ASSERT_EQ(answer.results.size(), 1u);
  const NodeHit& tape = answer.results[0];
  EXPECT_EQ(tape.id, tape_.id);
  EXPECT_EQ(tape.state, "removed");
  ASSERT_TRUE(tape.removal);
  EXPECT_EQ(tape.removal->revision, 5);
  EXPECT_EQ(tape.removal->seq, 4);
  ASSERT_TRUE(tape.surface);
  EXPECT_EQ(tape.surface->display(), "kitchen table") << "where it was last seen";
  EXPECT_TRUE(answer.unmatched.empty()) << "the word fits a node: a removed one";
  EXPECT_THAT(to_table(answer),
              HasSubstr("was removed at revision 5 (seq 4): in view at rev 5, not detected for 3 "
                        "frames; last seen on kitchen table"));
  const nlohmann::json json = to_json(answer);
  EXPECT_EQ(json["results"][0]["state"], "removed");
  EXPECT_EQ(json["results"][0]["removed"]["revision"], 5);
  // Before its removal it is a live answer; live matches rank before removed ones.
  EXPECT_EQ(ask("where is the tape roll at revision 4").results.at(0).state, "persistent");
  EXPECT_EQ(ask("list objects").results.size(), 2u) << "lists show live nodes only";
}

TEST_F(ScriptedScene, YesNoQuestionsAnswerWithTheEvidence) {
  Answer answer = ask("is there a hammer");
  ASSERT_TRUE(answer.yes);
  EXPECT_TRUE(*answer.yes);
  EXPECT_THAT(ids("is there a hammer"), ElementsAre(hammer_.id));
  EXPECT_FALSE(*ask("is there a banana").yes);
  EXPECT_TRUE(*ask("are there any mugs in the kitchen").yes);
  EXPECT_TRUE(*ask("is the mug still on the kitchen table").yes);
  // No, and where it is instead: the tape roll was removed from the table.
  answer = ask("is the tape roll on the kitchen table");
  EXPECT_FALSE(*answer.yes);
  ASSERT_EQ(answer.results.size(), 1u);
  EXPECT_EQ(answer.results[0].state, "removed");
  EXPECT_TRUE(*ask("is the tape roll on the kitchen table at revision 4").yes);
  EXPECT_THAT(to_table(ask("is there a hammer")), HasSubstr(": yes, 1 result"));
  EXPECT_EQ(to_json(ask("is there a banana"))["yes"], false);
}

TEST_F(ScriptedScene, ListsShowOnlyTheColourAsked) {
  EXPECT_THAT(ids("show me the blue mugs"), ElementsAre(ids("where is the mug").at(0)));
  EXPECT_TRUE(ids("show me the red mugs").empty());
  EXPECT_EQ(ask("where is the red mug").results.size(), 1u) << "a locate still ranks it";
}

TEST_F(ScriptedScene, AClassAloneAsksWhyOfEveryNodeAndLimitsApply) {
  QueryOptions options;
  options.audit_limit = 1;
  EXPECT_EQ(ask("why were objects spawned", options).audits.size(), 3u) << "not cut there";
  EXPECT_EQ(ask("why was the hammer spawned", options).audits.size(), 1u);
  options.limit = 2;
  EXPECT_EQ(ask("why were objects spawned", options).audits.size(), 2u);
}

TEST_F(ScriptedScene, ChangesListEveryEventOfTheRange) {
  Answer answer = ask("changes since revision 3");
  ASSERT_EQ(answer.changes.size(), 3u);
  EXPECT_EQ(answer.since->revision, 3);
  EXPECT_EQ(answer.changes[0].event.kind, "uncertain");
  EXPECT_EQ(answer.changes[0].state, "uncertain");
  EXPECT_EQ(answer.changes[1].event.kind, "remove");
  EXPECT_FALSE(answer.changes[1].state) << "removed: no state after it";
  EXPECT_EQ(answer.changes[1].label, "tape roll");
  EXPECT_EQ(answer.changes[2].event.kind, "recover");

  answer = ask("changes between revision 1 and revision 2");
  EXPECT_EQ(answer.changes.size(), 3u);
  answer = ask("changes at seq 2");
  ASSERT_EQ(answer.changes.size(), 1u);
  EXPECT_EQ(answer.changes[0].event.kind, "move");
  EXPECT_EQ(ask("changes since revision 6").changes.size(), 0u);
}

TEST_F(ScriptedScene, BothAccessPathsGiveTheSameAnswers) {
  for (const char* text :
       {"list objects", "where is the red hammer", "what is on the kitchen table",
        "what is in the kitchen", "what is near the mug", "list uncertain objects",
        "how many things are there", "history of the hammer", "why was the tape removed"}) {
    QueryOptions versions;
    versions.force_versions = true;
    EXPECT_EQ(to_json(ask(text)).dump(), to_json(ask(text, versions)).dump()) << text;
  }
}

TEST_F(ScriptedScene, AnsweringNeverWrites) {
  sqlite3* db = store_->db().handle();
  const int before = sqlite3_total_changes(db);
  const std::string file_before = testing::read_file(path());
  for (const char* text : {"list objects", "history of the hammer", "changes since revision 0",
                           "why was the tape removed", "what is within 2 m of the mug"})
    ask(text);
  EXPECT_EQ(sqlite3_total_changes(db), before);
  EXPECT_EQ(testing::read_file(path()), file_before);
  EXPECT_TRUE(sqlite3_db_readonly(db, "main"));
}

TEST_F(ScriptedScene, AWriterInProgressNeitherBlocksNorLeaksIntoAnswers) {
  Store writer_store = Store::open(path(), OpenMode::kExisting);
  {
    RevisionWriter writer(writer_store, frame(6));
    Node cup;
    cup.label = "cup";
    cup.box = box(4, 3, 0, 4.1, 3.1, 0.1);
    writer.spawn(cup, event(lost3dsg::EventKind::kSpawn, "new"));
    // Uncommitted: readers answer for revision 6 without waiting.
    EXPECT_EQ(ask("list objects").revision.revision, 6);
    EXPECT_TRUE(ask("where is the cup").results.empty());
    writer.commit();
  }
  const Answer answer = ask("where is the cup");
  EXPECT_EQ(answer.revision.revision, 7);
  EXPECT_EQ(answer.results.size(), 1u);
}

TEST_F(ScriptedScene, ExplainShowsTheReadingAndParameterisedSql) {
  const std::string plan = engine_->explain("where is the red hammer on the table at revision 3");
  EXPECT_THAT(plan, HasSubstr("label: hammer; colour: red"));
  EXPECT_THAT(plan, HasSubstr("revision 3"));
  EXPECT_THAT(plan, HasSubstr("lost3dsg_phrase_score(?1"));
  EXPECT_THAT(plan, ::testing::Not(HasSubstr("hammer'")));  // no word of the text is in the SQL
}

// A detector that calls one thing by two names as often ("mug", "cup") leaves a node labelled by
// one of them; a question may use the other. A label with a third of the votes (and two of them)
// is a name of the node, ranked below the label itself; a label seen once is none.
TEST(OtherLabels, ALabelWithAThirdOfTheVotesNamesTheNodeToo) {
  testing::TempDir dir;
  Store store = Store::open(dir / "scene.db", OpenMode::kCreate);
  Node mug;
  mug.label = "mug";
  mug.color = "blue";
  mug.box = box(1, 1, 0.75, 1.1, 1.1, 0.85);
  {
    RevisionWriter writer(store, frame(1));
    writer.spawn(mug, event(lost3dsg::EventKind::kSpawn, "no live node like it"));
    for (const char* label : {"mug", "cup", "mug", "cup", "beaker"})
      writer.vote(mug.id, label, std::nullopt, std::nullopt);
    writer.commit();
  }
  LexicalScorer scorer;
  QueryEngine engine(store, scorer);
  const Answer cup = engine.ask("where is the cup");
  ASSERT_EQ(cup.results.size(), 1u);
  EXPECT_EQ(cup.results[0].id, mug.id);
  EXPECT_DOUBLE_EQ(cup.results[0].score, 0.95);
  EXPECT_TRUE(cup.unmatched.empty());
  EXPECT_EQ(engine.ask("how many blue cups are there").count, 1);
  EXPECT_DOUBLE_EQ(engine.ask("where is the mug").results.at(0).score, 1.0);
  EXPECT_TRUE(engine.ask("where is the beaker").results.empty()) << "one vote of five";
}

// A node pruned in one frame and recovered in the next was gone at that frame: "where was the
// mug" then answers with the removal, though the node is live now (and was live before).
TEST(RemovedMatches, ANodeGoneForOneFrameIsAnsweredAsRemovedAtThatFrame) {
  testing::TempDir dir;
  Store store = Store::open(dir / "scene.db", OpenMode::kCreate);
  Node mug;
  mug.label = "mug";
  mug.box = box(1, 1, 0.75, 1.1, 1.1, 0.85);
  {
    RevisionWriter writer(store, frame(1));
    writer.spawn(mug, event(lost3dsg::EventKind::kSpawn, "no live node like it"));
    writer.commit();
  }
  {
    RevisionWriter writer(store, frame(2));
    writer.remove(mug.id, event(lost3dsg::EventKind::kRemove, "in view and not detected"));
    writer.commit();
  }
  {
    RevisionWriter writer(store, frame(3));
    mug.state = NodeState::kPersistent;
    writer.update(mug, event(lost3dsg::EventKind::kRecover, "seen again where it was"));
    writer.commit();
  }
  LexicalScorer scorer;
  QueryEngine engine(store, scorer);
  const Answer gone = engine.ask("where was the mug at revision 2");
  ASSERT_EQ(gone.results.size(), 1u);
  EXPECT_EQ(gone.results[0].state, "removed");
  ASSERT_TRUE(gone.results[0].removal);
  EXPECT_EQ(gone.results[0].removal->revision, 2);
  EXPECT_DOUBLE_EQ(gone.results[0].box.min.x(), 1.0) << "where it was last seen";
  for (const char* text : {"where was the mug at revision 1", "where is the mug"}) {
    const Answer live = engine.ask(text);
    ASSERT_EQ(live.results.size(), 1u) << text;
    EXPECT_EQ(live.results[0].state, "persistent") << text;
  }
}

TEST(QueryPlanner, ChoosesThePrimaryKeyForOldRevisionsAndTheAliveIndexForRecentOnes) {
  testing::TempDir dir;
  Store store = Store::open(dir / "many.db", OpenMode::kCreate);
  std::vector<Node> nodes(5);
  {
    RevisionWriter writer(store, frame(1));
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      nodes[i].label = "block";
      nodes[i].box = box(static_cast<double>(i), 0, 0, static_cast<double>(i) + 0.5, 0.5, 0.5);
      writer.spawn(nodes[i], event(lost3dsg::EventKind::kSpawn, "new"));
    }
    writer.commit();
  }
  for (int seq = 2; seq <= 40; ++seq) {
    RevisionWriter writer(store, frame(seq));
    for (Node& node : nodes) {
      node.box.max.z() += 0.01;
      writer.update(node, event(lost3dsg::EventKind::kUpdate, "seen"));
    }
    writer.commit();
  }
  Query query = parse("list objects at revision 2");
  EXPECT_EQ(make_plan(query, store, {}).access, Access::kVersionsByNode);
  query = parse("list objects at revision 39");
  EXPECT_EQ(make_plan(query, store, {}).access, Access::kVersionsAlive);
  query = parse("list objects");
  EXPECT_EQ(make_plan(query, store, {}).access, Access::kHead);

  LexicalScorer scorer;
  QueryEngine engine(store, scorer);
  for (int rev = 2; rev <= 40; rev += 7) {
    const Answer answer = engine.ask("list objects at revision " + std::to_string(rev));
    ASSERT_EQ(answer.results.size(), nodes.size());
    EXPECT_NEAR(answer.results[0].box.max.z(), 0.5 + 0.01 * (rev - 1), 1e-9) << rev;
  }
}

TEST(LexicalScorer, NormalisesPluralsMaterialsAndSpellings) {
  EXPECT_EQ(normalise_word("mugs"), "mug");
  EXPECT_EQ(normalise_word("boxes"), "box");
  EXPECT_EQ(normalise_word("batteries"), "battery");
  EXPECT_EQ(normalise_word("glass"), "glass");
  EXPECT_EQ(normalise_word("wooden"), "wood");
  EXPECT_EQ(normalise_word("grey"), "gray");
  EXPECT_EQ(normalise_word("robot's"), "robot");
  // Plural-only nouns stay as they are, irregular plurals are known (issue #17).
  for (const char* noun : {"scissors", "pliers", "sunglasses", "glasses", "tongs"})
    EXPECT_EQ(normalise_word(noun), noun);
  EXPECT_EQ(normalise_word("knives"), "knife");
}

TEST(LexicalScorer, RanksExactOverUnknownOverContradictingAttributes) {
  LexicalScorer scorer;
  const Query query = parse("where is the red hammer");
  const auto prepared = scorer.prepare(query.subject);
  const auto score = [&](std::optional<std::string_view> color, std::string_view label) {
    NodeText node;
    node.label = label;
    node.color = color;
    return prepared->score(node, 0);
  };
  const double red = score("red and brown", "hammer");
  const double unknown = score(std::nullopt, "hammer");
  const double blue = score("blue", "hammer");
  const double red_mug = score("red", "mug");
  EXPECT_DOUBLE_EQ(red, 1.0);
  EXPECT_GT(red, unknown);
  EXPECT_GT(unknown, blue);
  EXPECT_GT(blue, scorer.match_threshold()) << "another hammer is still a candidate";
  EXPECT_LT(unknown, scorer.count_threshold()) << "but not counted as a red hammer";
  EXPECT_LT(red_mug, scorer.match_threshold());
  EXPECT_THAT(prepared->interpretation(), HasSubstr("label: hammer"));
}

TEST(LexicalScorer, ReportsWordsThatFitNothing) {
  LexicalScorer scorer;
  const Query query = parse("where is the zebra hammer");
  const auto prepared = scorer.prepare(query.subject);
  NodeText node;
  node.label = "hammer";
  prepared->score(node, 0);
  const std::vector<UnmatchedWord> unmatched = prepared->unmatched();
  ASSERT_EQ(unmatched.size(), 1u);
  EXPECT_EQ(unmatched[0].word, "zebra");
}

}  // namespace
}  // namespace lost3dsg::query
