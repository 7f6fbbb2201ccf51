// engine/store/integrity.h and Store::open's checks: a sound history passes, each broken
// invariant is named, a damaged page is reported before a writer touches the file, and a file
// with our application id but not our tables is refused.
#include "engine/store/integrity.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "engine/store/scene_graph.h"
#include "engine/store/store.h"
#include "tests/support/test_support.h"

namespace lost3dsg {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using testing::TempDir;
using ::testing::ThrowsMessage;

// Two frames of source "a": a mug spawned, then updated (a second version).
void write_history(Store& store) {
  for (std::int64_t seq = 1; seq <= 2; ++seq) {
    RevisionInfo info;
    info.kind = "frame";
    info.source = "a";
    info.seq = seq;
    info.stamp = 100.0 * double(seq);
    RevisionWriter writer(store, info);
    Node node;
    node.label = "mug";
    node.box.min = {0, 0, double(seq)};
    node.box.max = {0.1, 0.1, double(seq) + 0.1};
    if (seq == 1) {
      writer.spawn(node, {EventKind::kSpawn, "new", std::nullopt, nullptr});
    } else {
      node.id = 1;
      writer.update(node, {EventKind::kUpdate, "seen again", std::nullopt, nullptr});
    }
    writer.commit();
  }
}

// Opening `path` for writing, as a callable for ThrowsMessage.
auto opening_for_writing(const std::filesystem::path& path) {
  return [path] { Store store = Store::open(path, OpenMode::kExisting); };
}

std::vector<std::string> checks_failing(Store& store) {
  std::vector<std::string> checks;
  for (const IntegrityProblem& problem : check_integrity(store)) checks.push_back(problem.check);
  return checks;
}

TEST(Integrity, ASoundHistoryPassesAndEachBrokenInvariantIsNamed) {
  TempDir dir;
  Store store = Store::open(dir / "scene.db", OpenMode::kCreate);
  write_history(store);
  EXPECT_TRUE(check_integrity(store).empty());
  Database& db = store.db();
  db.exec("PRAGMA foreign_keys = OFF");
  // A second revision for (a, 2), as a replay that ignored sources.last_seq would write.
  db.exec(
      "INSERT INTO revisions (kind, source, seq, stamp, applied_at) "
      "VALUES ('frame', 'a', 2, 200, 0)");
  EXPECT_THAT(checks_failing(store), ::testing::ElementsAre("revisions"));
  db.exec("DELETE FROM revisions WHERE rev = 3");
  // The first version reaching past the second's start.
  db.exec("UPDATE node_versions SET rev_to = 5 WHERE node_id = 1 AND rev_from = 1");
  const std::vector<IntegrityProblem> overlap = check_integrity(store);
  ASSERT_FALSE(overlap.empty());
  EXPECT_EQ(overlap[0].check, "versions");
  EXPECT_THAT(overlap[0].detail, HasSubstr("node 1: versions from 1 to 5 and from 2 overlap"));
  db.exec("UPDATE node_versions SET rev_to = 2 WHERE node_id = 1 AND rev_from = 1");
  // A live node without a current version, and an event pointing at a revision it had none in.
  db.exec("UPDATE node_versions SET rev_to = 3 WHERE node_id = 1 AND rev_from = 2");
  db.exec("INSERT INTO events (rev, node_id, kind, reason) VALUES (1, 1, 'update', 'x')");
  db.exec("DELETE FROM node_versions WHERE node_id = 1 AND rev_from = 1");
  const std::vector<std::string> failing = checks_failing(store);
  EXPECT_THAT(failing, ::testing::Contains("versions"));
  EXPECT_THAT(failing, ::testing::Contains("events"));
  // A reference to a node that does not exist.
  db.exec("INSERT INTO events (rev, node_id, kind, reason) VALUES (1, 99, 'spawn', 'x')");
  EXPECT_THAT(checks_failing(store), ::testing::Contains("foreign_keys"));
}

TEST(Integrity, ADamagedPageIsReportedBeforeAWriterTouchesTheFile) {
  TempDir dir;
  const auto path = dir / "scene.db";
  std::int64_t events_page = 0, page_size = 0;
  {
    Store store = Store::open(path, OpenMode::kCreate);
    write_history(store);
    store.db().exec("PRAGMA wal_checkpoint(TRUNCATE)");
    auto root = store.db().prepare("SELECT rootpage FROM sqlite_schema WHERE name = 'events'");
    ASSERT_TRUE(root.step());
    events_page = root.column_int(0);
    page_size = store.db().pragma_int("page_size");
  }
  {
    // Garbage over the events table's root page: a table ingest reads only when it writes one.
    std::fstream file(path, std::ios::in | std::ios::out | std::ios::binary);
    file.seekp(static_cast<std::streamoff>((events_page - 1) * page_size));
    file << std::string(static_cast<std::size_t>(page_size), '\x5a');
  }
  const std::string damaged = testing::read_file(path);
  EXPECT_THAT(opening_for_writing(path),
              ThrowsMessage<std::runtime_error>(
                  AllOf(HasSubstr("the database is damaged"), HasSubstr("nothing was written"))));
  EXPECT_EQ(testing::read_file(path), damaged) << "the writer changed nothing";
  Store reader = Store::open(path, OpenMode::kReadOnly);
  const std::vector<IntegrityProblem> problems = check_integrity(reader);
  ASSERT_FALSE(problems.empty());
  EXPECT_EQ(problems[0].check, "integrity_check");
}

TEST(Integrity, OurApplicationIdWithoutOurTablesIsNotOurs) {
  TempDir dir;
  const auto path = dir / "other.db";
  {
    Database db = Database::open(path, Database::Mode::kReadWriteCreate);
    db.exec("PRAGMA application_id = 1278428243");
    db.exec("PRAGMA user_version = 3");
    db.exec("CREATE TABLE accounts (id INTEGER PRIMARY KEY, owner TEXT)");
  }
  const std::string before = testing::read_file(path);
  EXPECT_THAT(opening_for_writing(path),
              ThrowsMessage<std::runtime_error>(HasSubstr("not a lost3dsg database")));
  EXPECT_EQ(testing::read_file(path), before) << "never migrated";
}

}  // namespace
}  // namespace lost3dsg
