#include "engine/store/store.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/store/migrations.h"
#include "tests/support/test_support.h"

namespace lost3dsg {
namespace {

using ::testing::HasSubstr;
using testing::TempDir;

TEST(Migrations, AreConsecutiveFromOne) {
  const auto& all = embedded_migrations();
  ASSERT_FALSE(all.empty());
  for (std::size_t i = 0; i < all.size(); ++i) EXPECT_EQ(all[i].version, static_cast<int>(i) + 1);
  EXPECT_EQ(latest_schema_version(), all.back().version);
}

std::string table_sql(Database& db, const std::string& table) {
  auto stmt = db.prepare("SELECT sql FROM sqlite_schema WHERE type = 'table' AND name = ?1");
  stmt.bind(1, table);
  return stmt.step() ? stmt.column_text(0) : std::string();
}

// Migration 004 rewrites CHECK (x IN (...)) as comparisons in place; on a database written by
// schema 003 it must keep the rows, refuse the same bad values and leave the file sound.
TEST(Migrations, ChecksBecomeComparisonsOnAnUpgradedDatabase) {
  TempDir dir;
  {
    Database db = Database::open(dir / "scene.db", Database::Mode::kReadWriteCreate);
    for (const Migration& migration : embedded_migrations()) {
      if (migration.version > 3) break;
      db.exec(migration.sql);
    }
    db.exec("PRAGMA user_version = 3");
    db.exec("INSERT INTO revisions (kind, applied_at) VALUES ('map', 0)");
    db.exec(
        "INSERT INTO nodes (layer, state, label, min_x, min_y, min_z, max_x, max_y, max_z, "
        "first_seen_seq, last_seen_seq, observations, created_rev, updated_rev) "
        "VALUES ('object', 'persistent', 'mug', 0, 0, 0, 1, 1, 1, 0, 0, 1, 1, 1)");
    db.exec("INSERT INTO events (rev, node_id, kind, reason) VALUES (1, 1, 'spawn', 'seen')");
    EXPECT_THAT(table_sql(db, "events"), HasSubstr("kind IN ("));
  }
  Store store = Store::open(dir / "scene.db", OpenMode::kExisting);
  Database& db = store.db();
  EXPECT_EQ(db.pragma_int("user_version"), latest_schema_version());
  for (const char* table : {"nodes", "events", "node_attribute_votes"}) {
    EXPECT_THAT(table_sql(db, table), ::testing::Not(HasSubstr(" IN ("))) << table;
    EXPECT_THAT(table_sql(db, table), HasSubstr("CHECK (")) << table;
  }
  EXPECT_THAT(table_sql(db, "nodes"), HasSubstr("moved_to INTEGER"));  // 003's column kept
  auto kept = db.prepare("SELECT count(*) FROM events WHERE kind = 'spawn'");
  kept.step();
  EXPECT_EQ(kept.column_int(0), 1);
  auto check = db.prepare("PRAGMA integrity_check");
  check.step();
  EXPECT_EQ(check.column_text(0), "ok");
  EXPECT_THROW(
      db.exec("INSERT INTO events (rev, node_id, kind, reason) VALUES (1, 1, 'moved', 'x')"),
      std::exception);
  EXPECT_THROW(db.exec("UPDATE nodes SET state = 'gone' WHERE id = 1"), std::exception);
  EXPECT_THROW(db.exec("UPDATE nodes SET layer = 'shelf' WHERE id = 1"), std::exception);
  EXPECT_THROW(db.exec("INSERT INTO node_attribute_votes (node_id, attribute, value, votes, "
                       "last_rev) VALUES (1, 'shape', 'round', 1, 1)"),
               std::exception);
  db.exec(
      "INSERT INTO node_attribute_votes (node_id, attribute, value, votes, last_rev) "
      "VALUES (1, 'material', 'ceramic', 1, 1)");
  // What the rewrite is for: checking a row no longer builds a temporary b-tree.
  auto plan = db.prepare(
      "EXPLAIN INSERT INTO events (rev, node_id, kind, reason) VALUES (1, 1, 'move', 'x')");
  bool ephemeral = false;
  while (plan.step()) ephemeral = ephemeral || plan.column_text(1) == "OpenEphemeral";
  EXPECT_FALSE(ephemeral);
}

TEST(Store, NewDatabaseIsMigratedMarkedAndInWalMode) {
  TempDir dir;
  Store store = Store::open(dir / "scene.db", OpenMode::kCreate);
  EXPECT_EQ(store.db().pragma_int("user_version"), latest_schema_version());
  EXPECT_EQ(store.db().pragma_int("application_id"), 1278428243);
  EXPECT_EQ(store.db().pragma_int("foreign_keys"), 1);
  auto mode = store.db().prepare("PRAGMA journal_mode");
  mode.step();
  EXPECT_EQ(mode.column_text(0), "wal");
  EXPECT_EQ(store.head_revision(), 0);
}

TEST(Store, ReopeningKeepsDataAndVersion) {
  TempDir dir;
  {
    Store store = Store::open(dir / "scene.db", OpenMode::kCreate);
    store.db().exec("INSERT INTO revisions (kind, applied_at) VALUES ('map', 0)");
  }
  Store store = Store::open(dir / "scene.db", OpenMode::kExisting);
  EXPECT_EQ(store.head_revision(), 1);
  EXPECT_EQ(store.db().pragma_int("user_version"), latest_schema_version());
}

TEST(Store, RefusesDatabaseFromNewerVersion) {
  TempDir dir;
  { Store::open(dir / "scene.db", OpenMode::kCreate); }
  {
    Database db = Database::open(dir / "scene.db", Database::Mode::kReadWrite);
    db.exec("PRAGMA user_version = " + std::to_string(latest_schema_version() + 1));
  }
  for (OpenMode mode : {OpenMode::kExisting, OpenMode::kReadOnly}) {
    try {
      Store::open(dir / "scene.db", mode);
      FAIL() << "a newer database was opened";
    } catch (const std::runtime_error& error) {
      EXPECT_THAT(error.what(), HasSubstr("newer than this lost3dsg"));
    }
  }
}

TEST(Store, RefusesForeignSqliteFileWithoutModifyingIt) {
  TempDir dir;
  const auto path = dir / "other.db";
  {
    Database db = Database::open(path, Database::Mode::kReadWriteCreate);
    db.exec("CREATE TABLE t (x); INSERT INTO t VALUES (1);");
  }
  const std::string before = testing::read_file(path);
  for (OpenMode mode : {OpenMode::kCreate, OpenMode::kExisting, OpenMode::kReadOnly}) {
    try {
      Store::open(path, mode);
      FAIL() << "a foreign database was opened";
    } catch (const std::runtime_error& error) {
      EXPECT_THAT(error.what(), HasSubstr("not a lost3dsg database"));
      EXPECT_THAT(error.what(), HasSubstr(path.string()));
    }
  }
  EXPECT_EQ(testing::read_file(path), before);
  EXPECT_FALSE(std::filesystem::exists(path.string() + "-wal"));
}

TEST(Store, RefusesNonSqliteFileWithoutModifyingIt) {
  TempDir dir;
  const auto path = dir / "notes.txt";
  const std::string text(8192, 'x');
  testing::write_file(path, text);
  EXPECT_THROW(Store::open(path, OpenMode::kCreate), std::runtime_error);
  EXPECT_EQ(testing::read_file(path), text);
}

TEST(Store, ReadOnlyCannotWrite) {
  TempDir dir;
  { Store::open(dir / "scene.db", OpenMode::kCreate); }
  Store store = Store::open(dir / "scene.db", OpenMode::kReadOnly);
  EXPECT_THROW(store.db().exec("INSERT INTO revisions (kind, applied_at) VALUES ('map', 0)"),
               SqliteError);
}

TEST(Store, MissingFileIsAnErrorUnlessCreating) {
  TempDir dir;
  EXPECT_THROW(Store::open(dir / "absent.db", OpenMode::kExisting), std::runtime_error);
  EXPECT_THROW(Store::open(dir / "absent.db", OpenMode::kReadOnly), std::runtime_error);
  EXPECT_FALSE(std::filesystem::exists(dir / "absent.db"));
}

}  // namespace
}  // namespace lost3dsg
