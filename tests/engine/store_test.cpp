#include "engine/store.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/migrations.h"
#include "tests/support/test_support.h"

namespace lost3dsg {
namespace {

using ::testing::HasSubstr;
using testing::TempDir;

std::int64_t pragma(Database& db, const std::string& name) {
  auto stmt = db.prepare("PRAGMA " + name);
  stmt.step();
  return stmt.column_int(0);
}

TEST(Migrations, AreConsecutiveFromOne) {
  const auto& all = embedded_migrations();
  ASSERT_FALSE(all.empty());
  for (std::size_t i = 0; i < all.size(); ++i) EXPECT_EQ(all[i].version, static_cast<int>(i) + 1);
  EXPECT_EQ(latest_schema_version(), all.back().version);
}

TEST(Store, NewDatabaseIsMigratedMarkedAndInWalMode) {
  TempDir dir;
  Store store = Store::open(dir / "scene.db", OpenMode::kCreate);
  EXPECT_EQ(pragma(store.db(), "user_version"), latest_schema_version());
  EXPECT_EQ(pragma(store.db(), "application_id"), 1278428243);
  EXPECT_EQ(pragma(store.db(), "foreign_keys"), 1);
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
  EXPECT_EQ(pragma(store.db(), "user_version"), latest_schema_version());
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
