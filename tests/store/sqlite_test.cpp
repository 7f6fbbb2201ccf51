// engine/store/sqlite.h: the statement cache of Database::prepare_cached() and ReadTransaction.
#include "engine/store/sqlite.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "tests/support/test_support.h"

namespace lost3dsg {
namespace {

//! How many statements the connection has prepared and not finalized.
int statements(const Database& db) {
  int count = 0;
  for (sqlite3_stmt* stmt = sqlite3_next_stmt(db.handle(), nullptr); stmt != nullptr;
       stmt = sqlite3_next_stmt(db.handle(), stmt))
    ++count;
  return count;
}

TEST(StatementCache, ReusesAFinishedStatementWithItsBindingsCleared) {
  Database db = Database::open(":memory:", Database::Mode::kReadWriteCreate);
  db.exec("CREATE TABLE t (x INTEGER); INSERT INTO t VALUES (1), (2), (3)");
  const char* sql = "SELECT count(*) FROM t WHERE x >= ?1";
  {
    Statement stmt = db.prepare_cached(sql);
    stmt.bind(1, 2);
    ASSERT_TRUE(stmt.step());
    EXPECT_EQ(stmt.column_int(0), 2);
  }
  EXPECT_EQ(statements(db), 1) << "kept, not finalized";
  {
    Statement again = db.prepare_cached(sql);
    EXPECT_EQ(statements(db), 1) << "the same statement, not compiled again";
    ASSERT_TRUE(again.step());
    EXPECT_EQ(again.column_int(0), 0) << "the old binding is gone: x >= NULL";
    again.reset();
    again.bind(1, 1);
    ASSERT_TRUE(again.step());
    EXPECT_EQ(again.column_int(0), 3);
    Statement second = db.prepare_cached(sql);  // the first is still in use
    EXPECT_EQ(statements(db), 2);
    second.bind(1, 3);
    ASSERT_TRUE(second.step());
    EXPECT_EQ(second.column_int(0), 1);
  }
  EXPECT_EQ(statements(db), 1) << "one idle statement per text";
  Database moved = std::move(db);
  {
    Statement after_move = moved.prepare_cached(sql);
    EXPECT_EQ(statements(moved), 1);
  }
  EXPECT_EQ(statements(moved), 1);
}

//! How many of this process's open files are `path`.
int open_files(const std::filesystem::path& path) {
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator("/proc/self/fd")) {
    std::error_code error;
    if (std::filesystem::read_symlink(entry.path(), error) == path) ++count;
  }
  return count;
}

TEST(StatementCache, ClosingTheDatabaseFinalizesIdleStatements) {
  testing::TempDir dir;
  const std::filesystem::path file = std::filesystem::canonical(dir.path()) / "a.db";
  {
    Database db = Database::open(file, Database::Mode::kReadWriteCreate);
    db.exec("CREATE TABLE t (x INTEGER)");
    db.prepare_cached("SELECT x FROM t");
    EXPECT_EQ(open_files(file), 1);
  }
  EXPECT_EQ(open_files(file), 0) << "an idle statement would keep the connection open";
}

TEST(ReadTransaction, SeesOneCommitWhileAnotherConnectionWrites) {
  testing::TempDir dir;
  Database writer = Database::open(dir / "a.db", Database::Mode::kReadWriteCreate);
  writer.exec("PRAGMA journal_mode = WAL; CREATE TABLE t (x INTEGER); INSERT INTO t VALUES (1)");
  Database reader = Database::open(dir / "a.db", Database::Mode::kReadOnly);
  const auto count = [&] {
    Statement stmt = reader.prepare_cached("SELECT count(*) FROM t");
    stmt.step();
    return stmt.column_int(0);
  };
  {
    ReadTransaction snapshot(reader);
    EXPECT_EQ(count(), 1);
    writer.exec("INSERT INTO t VALUES (2)");
    EXPECT_EQ(count(), 1) << "the snapshot holds";
    ReadTransaction nested(reader);  // inside one already open: nothing of its own
    EXPECT_EQ(count(), 1);
  }
  EXPECT_EQ(count(), 2);
  EXPECT_NE(sqlite3_get_autocommit(reader.handle()), 0) << "ended";
}

}  // namespace
}  // namespace lost3dsg
