// The shell session (query/shell.h) driven line by line: dot commands, output modes, pinned
// revisions, and above all that no line, however crafted, can modify the database.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sstream>

#include "engine/store/scene_graph.h"
#include "engine/store/store.h"
#include "query/shell.h"
#include "tests/support/test_support.h"

namespace lost3dsg::query {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

class ShellTest : public ::testing::Test {
 protected:
  void SetUp() override {
    {
      Store store = Store::open(path(), OpenMode::kCreate);
      for (int seq = 1; seq <= 3; ++seq) {
        RevisionInfo info;
        info.kind = "frame";
        info.seq = seq;
        info.stamp = 100.0 * seq;
        RevisionWriter writer(store, info);
        Node node;
        node.label = seq == 1 ? "mug" : seq == 2 ? "hammer" : "book";
        node.color = "red";
        node.box.min = {double(seq), 0, 0};
        node.box.max = {double(seq) + 0.2, 0.2, 0.2};
        writer.spawn(node, {lost3dsg::EventKind::kSpawn, "new", std::nullopt, nullptr});
        writer.commit();
      }
    }
    store_ = std::make_unique<Store>(Store::open(path(), OpenMode::kReadOnly));
    shell_ = std::make_unique<Shell>(*store_, scorer_);
  }

  std::filesystem::path path() const { return dir_ / "shell.db"; }

  struct Output {
    bool ok;
    std::string out, err;
  };
  Output run(const std::string& line) {
    std::ostringstream out, err;
    const Shell::Outcome outcome = shell_->handle(line, out, err);
    return {outcome.ok, out.str(), err.str()};
  }

  testing::TempDir dir_;
  LexicalScorer scorer_;
  std::unique_ptr<Store> store_;
  std::unique_ptr<Shell> shell_;
};

TEST_F(ShellTest, AnswersQueriesAsTablesOrJson) {
  Output output = run("where is the red hammer");
  EXPECT_TRUE(output.ok) << output.err;
  EXPECT_THAT(output.out, StartsWith("revision 3 (seq 3, 1970-01-01T00:05:00Z): 1 result\n"));
  EXPECT_THAT(output.out, HasSubstr("hammer"));
  EXPECT_EQ(run(".mode json").out, "mode json\n");
  output = run("where is the red hammer");
  const nlohmann::json answer = nlohmann::json::parse(output.out);
  EXPECT_EQ(answer["revision"], 3);
  EXPECT_EQ(answer["results"][0]["label"], "hammer");
  EXPECT_FALSE(run(".mode yaml").ok);
  EXPECT_EQ(shell_->mode(), OutputMode::kJson);
}

TEST_F(ShellTest, ErrorsGoToTheErrorStreamWithACaret) {
  const Output output = run("wher is the mug");
  EXPECT_FALSE(output.ok);
  EXPECT_EQ(output.out, "");
  EXPECT_THAT(output.err, HasSubstr("  ^^^^\n"));
  EXPECT_THAT(output.err, HasSubstr("did you mean: where is the mug"));
  EXPECT_FALSE(run(".frobnicate").ok);
  EXPECT_TRUE(run("").ok);
  EXPECT_TRUE(run("-- a comment in a script").ok);
}

TEST_F(ShellTest, AtPinsTheRevisionUntilHead) {
  EXPECT_EQ(shell_->prompt(), "lost3dsg> ");
  EXPECT_EQ(run(".at 1").out, "answering for revision 1\n");
  EXPECT_EQ(shell_->prompt(), "lost3dsg@1> ");
  EXPECT_THAT(run("list objects").out, HasSubstr("revision 1 (seq 1"));
  EXPECT_THAT(run("list objects at revision 2").out, HasSubstr("revision 2 (seq 2"))
      << "a time in the query wins";
  EXPECT_THAT(run(".revision").out, HasSubstr("answering for revision 1"));
  EXPECT_EQ(run(".at seq 2").out, "answering for revision 2\n");
  EXPECT_FALSE(run(".at 9").ok);
  EXPECT_EQ(shell_->prompt(), "lost3dsg@2> ") << "a failed .at changes nothing";
  EXPECT_THAT(run(".at head").out, HasSubstr("head revision (3)"));
  EXPECT_EQ(shell_->prompt(), "lost3dsg> ");
}

TEST_F(ShellTest, SqlReadsAndSchemaShows) {
  Output output = run(".sql SELECT id, label FROM nodes ORDER BY id");
  EXPECT_TRUE(output.ok) << output.err;
  EXPECT_EQ(output.out, "id  label\n1   mug\n2   hammer\n3   book\n(3 rows)\n");
  output = run(".sql WITH r AS (SELECT max(rev) AS head FROM revisions) SELECT head FROM r;");
  EXPECT_TRUE(output.ok) << output.err;
  EXPECT_THAT(output.out, HasSubstr("3"));
  EXPECT_TRUE(run(".sql PRAGMA table_info(nodes)").ok);
  EXPECT_TRUE(run(".sql PRAGMA user_version").ok);
  run(".mode json");
  output = run(".sql SELECT id, color, min_x FROM nodes WHERE id = 1");
  EXPECT_EQ(output.out, "[{\"color\":\"red\",\"id\":1,\"min_x\":1.0}]\n");
  output = run(".schema node_versions");
  EXPECT_THAT(output.out, HasSubstr("CREATE TABLE node_versions"));
  EXPECT_THAT(output.out, HasSubstr("CREATE INDEX node_versions_alive"));
  EXPECT_FALSE(run(".schema no_such_table").ok);
  EXPECT_THAT(run(".help").out, HasSubstr("where is the red hammer"));
  EXPECT_THAT(run(".explain where is the mug").out, HasSubstr("label: mug"));
}

TEST_F(ShellTest, RawSqlCannotWrite) {
  const std::string before = testing::read_file(path());
  const std::filesystem::path copy = dir_ / "copy.db";
  const std::filesystem::path attached = dir_ / "attached.db";
  const std::vector<std::string> attempts = {
      ".sql DELETE FROM nodes",
      ".sql delete from nodes",
      ".sql UPDATE nodes SET label = 'x'",
      ".sql INSERT INTO revisions (kind, applied_at) VALUES ('map', 0)",
      ".sql DROP TABLE nodes",
      ".sql CREATE TABLE t (x)",
      ".sql CREATE TEMP TABLE t (x)",
      ".sql ALTER TABLE nodes ADD COLUMN x",
      ".sql REPLACE INTO nodes (id) VALUES (1)",
      ".sql WITH x AS (SELECT 1) DELETE FROM nodes",
      ".sql WITH x AS (SELECT 1) INSERT INTO nodes (id) SELECT 1",
      ".sql SELECT 1; DELETE FROM nodes",
      ".sql PRAGMA query_only = 0",
      ".sql PRAGMA query_only(0)",
      ".sql PRAGMA writable_schema = 1",
      ".sql PRAGMA journal_mode = DELETE",
      ".sql PRAGMA user_version = 99",
      ".sql VACUUM",
      ".sql VACUUM INTO '" + copy.string() + "'",
      ".sql ATTACH DATABASE '" + attached.string() + "' AS a",
      ".sql SELECT load_extension('/tmp/x')",
      ".sql REINDEX",
      ".sql ANALYZE",
      ".sql BEGIN",
      ".sql SAVEPOINT s",
      ".sql SELECT lost3dsg_phrase_score(0, 1, 'a', NULL, NULL, NULL, NULL)",
  };
  for (const std::string& attempt : attempts) {
    const Output output = run(attempt);
    EXPECT_FALSE(output.ok) << attempt << " was accepted: " << output.out;
    EXPECT_THAT(output.err, StartsWith("error: ")) << attempt;
  }
  EXPECT_EQ(testing::read_file(path()), before);
  EXPECT_FALSE(std::filesystem::exists(copy));
  EXPECT_FALSE(std::filesystem::exists(attached));
  EXPECT_THAT(run(".sql SELECT count(*) AS n FROM nodes").out, HasSubstr("3"));
  EXPECT_EQ(sqlite3_total_changes(store_->db().handle()), 0);
}

// A typo in .sql cannot hold the shell or its memory: a recursive CTE without an end is stopped
// at the time bound, randomblob(1e9) is refused by the length bound, a long answer is cut, and
// the shell answers the next line.
TEST_F(ShellTest, SqlStatementsAreBoundedInTimeLengthAndRows) {
  SqlBounds bounds;
  bounds.seconds = 0.2;
  bounds.max_value_bytes = 1 << 20;
  bounds.max_rows = 50;
  shell_ = std::make_unique<Shell>(*store_, scorer_, QueryOptions{}, bounds);
  Output output =
      run(".sql WITH RECURSIVE n(i) AS (SELECT 1 UNION ALL SELECT i + 1 FROM n) "
          "SELECT count(*) FROM n");
  EXPECT_FALSE(output.ok);
  EXPECT_THAT(output.err, HasSubstr(".sql: stopped after 0.2 s"));
  output = run(".sql SELECT length(randomblob(1000000000))");
  EXPECT_FALSE(output.ok);
  EXPECT_THAT(output.err, HasSubstr("a value longer than 1048576 bytes"));
  output =
      run(".sql WITH RECURSIVE n(i) AS (SELECT 1 UNION ALL SELECT i + 1 FROM n) SELECT i FROM n");
  EXPECT_TRUE(output.ok) << output.err;
  EXPECT_THAT(output.out, HasSubstr("(the first 50 rows; more were not read: --sql-max-rows)"));
  EXPECT_THAT(run(".sql SELECT count(*) AS n FROM nodes").out, HasSubstr("(1 row)"));
  EXPECT_THAT(run(".sql SELECT length(randomblob(1000)) AS n").out, HasSubstr("1000"))
      << "the bounds are the statement's, restored after a refusal";
}

TEST_F(ShellTest, DrawWritesThePictureOfThePinnedRevisionAndNothingElse) {
  run(".at 2");
  const Output drawn = run(".draw " + (dir_ / "two.dot").string());
  EXPECT_TRUE(drawn.ok) << drawn.err;
  EXPECT_EQ(drawn.out, "drew revision 2 to " + (dir_ / "two.dot").string() + "\n");
  const std::string graph = testing::read_file(dir_ / "two.dot");
  EXPECT_THAT(graph, HasSubstr("revision 2 (seq 2)"));
  EXPECT_THAT(graph, HasSubstr("hammer"));
  EXPECT_THAT(graph, ::testing::Not(HasSubstr("book"))) << "spawned at revision 3";
  EXPECT_THAT(run(".draw").err, HasSubstr(".draw takes a file"));
  EXPECT_THAT(run(".draw picture.gif").err, HasSubstr("picture.gif: a picture is a map (.png)"));
  EXPECT_EQ(store_->head_revision(), 3);
}

TEST_F(ShellTest, CompletesCommandsAndWords) {
  EXPECT_THAT(shell_->completions(".s"), ::testing::ElementsAre(".sql", ".schema"));
  EXPECT_THAT(shell_->completions(".d"), ::testing::ElementsAre(".draw"));
  EXPECT_THAT(shell_->completions("hist"), ::testing::ElementsAre("history"));
  EXPECT_TRUE(shell_->completions("zzz").empty());
}

TEST_F(ShellTest, QuitEndsTheSession) {
  std::ostringstream out, err;
  EXPECT_TRUE(shell_->handle(".quit", out, err).quit);
  EXPECT_TRUE(shell_->handle(".exit", out, err).quit);
  EXPECT_FALSE(shell_->handle("list objects", out, err).quit);
}

}  // namespace
}  // namespace lost3dsg::query
