// `lost3dsg query`, `lost3dsg history` and `lost3dsg shell` as a user runs them: exit statuses,
// messages, the shell through a pipe and through a pseudo-terminal (GNU readline).
#include <poll.h>
#include <pty.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <nlohmann/json.hpp>

#include "tests/support/test_support.h"

namespace lost3dsg {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using testing::quoted;
using testing::run_lost3dsg;
using testing::TempDir;

const std::string kStream = std::string(LOST3DSG_SOURCE_DIR) + "/tests/golden/query/stream.jsonl";

class QueryCli : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto ingest = run_lost3dsg("ingest " + quoted(db()) + " " + quoted(kStream));
    ASSERT_EQ(ingest.status, 0) << ingest.err;
  }
  std::string db() const { return (dir_ / "scene.db").string(); }
  testing::CommandResult query(const std::string& text, const std::string& options = "") {
    return run_lost3dsg("query " + quoted(db()) + " " + quoted(text) + " --scorer lexical " +
                        options);
  }
  testing::CommandResult shell(const std::string& input, const std::string& options = "") {
    testing::write_file(dir_ / "input.txt", input);
    return run_lost3dsg("shell " + quoted(db()) + " --scorer lexical " + options + " < " +
                        quoted((dir_ / "input.txt").string()));
  }
  TempDir dir_;
};

TEST_F(QueryCli, AnswersAsJsonWithTheSpecMembers) {
  const auto result = query("where is the red hammer", "--json");
  ASSERT_EQ(result.status, 0) << result.err;
  const nlohmann::json answer = nlohmann::json::parse(result.out);
  EXPECT_EQ(answer["query"], "where is the red hammer");
  EXPECT_EQ(answer["revision"], 11);
  ASSERT_FALSE(answer["results"].empty());
  for (const char* member : {"id", "label", "score", "min", "max", "room", "surface", "state"})
    EXPECT_TRUE(answer["results"][0].contains(member)) << member;
  EXPECT_EQ(answer["results"][0]["label"], "hammer");
}

TEST_F(QueryCli, AnswersAsATableForPeople) {
  const auto result = query("what is on the kitchen table");
  ASSERT_EQ(result.status, 0) << result.err;
  EXPECT_THAT(result.out, HasSubstr("revision 11 (seq 10, 2025-12-13T18:21:40Z)"));
  EXPECT_THAT(result.out, HasSubstr("id  label"));
  EXPECT_THAT(result.out, HasSubstr("place read as: #3 kitchen table"));
}

TEST_F(QueryCli, TheDefaultScorerSaysWhichItUsed) {
  const auto result = run_lost3dsg("query " + quoted(db()) + " 'where is the red hammer' --json");
  ASSERT_EQ(result.status, 0) << result.err;
  const std::string scorer = nlohmann::json::parse(result.out)["scorer"];
  EXPECT_TRUE(scorer == "semantic" ||
              (scorer == "lexical" && result.err.find("lost3dsg: note:") == 0))
      << scorer << ": " << result.err;
}

// --profile and --config, the common options of docs/export-format.md: the phrase scorer
// compares colours and terms as that configuration says; a bad one is refused naming the key.
TEST_F(QueryCli, QueryHistoryAndShellTakeAProfileAndAConfig) {
  testing::write_file(dir_ / "rgb.json", R"({"lsf": {"colour_metric": "rgb"}})");
  testing::write_file(dir_ / "cielab.json", R"({"lsf": {"colour_metric": "cielab"}})");
  testing::write_file(dir_ / "typo.json", R"({"lsf": {"colour_metrik": "rgb"}})");
  const std::string text = quoted("where is the crimson hammer");
  const auto score = [&](const std::string& config) {
    const auto result = run_lost3dsg("query " + quoted(db()) + " " + text + " --json --config " +
                                     quoted((dir_ / config).string()));
    EXPECT_EQ(result.status, 0) << result.err;
    const nlohmann::json answer = nlohmann::json::parse(result.out);
    return std::pair(
        answer["scorer"].get<std::string>(),
        answer["results"].empty() ? -1.0 : answer["results"][0]["score"].get<double>());
  };
  const auto [scorer, rgb] = score("rgb.json");
  const double cielab = score("cielab.json").second;
  if (scorer == "semantic") {
    EXPECT_NE(rgb, cielab) << "the colour metric reaches the scorer";
  }

  EXPECT_EQ(query("where is the red hammer", "--profile paper").status, 0);
  EXPECT_EQ(
      run_lost3dsg("history " + quoted(db()) + " hammer --scorer lexical --profile paper").status,
      0);
  EXPECT_EQ(shell(".help\n", "--profile paper").status, 0);
  const auto typo =
      query("where is the red hammer", "--config " + quoted((dir_ / "typo.json").string()));
  EXPECT_EQ(typo.status, 1);
  EXPECT_THAT(typo.err, HasSubstr("colour_metrik"));
  const auto unknown = query("where is the red hammer", "--profile fancy");
  EXPECT_EQ(unknown.status, 1);
  EXPECT_THAT(unknown.err, HasSubstr("unknown profile \"fancy\""));
}

// A label with an escape sequence (a hostile stream, or a VLM's stray bytes) reaches a person's
// terminal shown, never obeyed: query, history and the shell's .sql print "\x1b"; JSON keeps the
// exact text.
TEST(QueryCliOutput, ControlCharactersInStoredTextAreShownNotSentToTheTerminal) {
  TempDir dir;
  const std::string db = (dir / "scene.db").string();
  testing::write_file(
      dir / "stream.jsonl",
      R"({"type": "frame", "seq": 1, "stamp": 1765650000, "detections": [{"label": "mug\u001b[2J",)"
      R"( "description": "red\u0007 mug\u009b", "min": [1, 1, 0.7], "max": [1.1, 1.1, 0.8]}]})"
      "\n");
  ASSERT_EQ(run_lost3dsg("ingest -q " + quoted(db) + " " + quoted(dir / "stream.jsonl")).status, 0);
  for (const std::string& command : {"query " + quoted(db) + " 'list objects' --scorer lexical",
                                     "history " + quoted(db) + " 'mug' --scorer lexical"}) {
    const auto result = run_lost3dsg(command);
    EXPECT_EQ(result.status, 0) << command << ": " << result.err;
    EXPECT_THAT(result.out, HasSubstr("mug\\x1b[2J")) << command;
    EXPECT_EQ(result.out.find('\x1b'), std::string::npos) << command;
  }
  testing::write_file(dir / "input.txt", ".sql SELECT label, description FROM nodes\n");
  const auto sql =
      run_lost3dsg("shell " + quoted(db) + " --scorer lexical < " + quoted(dir / "input.txt"));
  EXPECT_THAT(sql.out, HasSubstr("red\\x07 mug\\u009b"));
  EXPECT_EQ(sql.out.find('\a'), std::string::npos);
  const auto json = run_lost3dsg("query " + quoted(db) + " 'list objects' --scorer lexical --json");
  ASSERT_EQ(json.status, 0) << json.err;
  EXPECT_EQ(nlohmann::json::parse(json.out)["results"][0]["label"], "mug\x1b[2J");
}

// "No node fits" is the answer only when nothing does: a head that fitted no label by word
// vectors and WordNet ("macbook", "notebook computer") is read again by the sentence model.
TEST_F(QueryCli, AHeadThatFitsNoLabelIsReadAgainBeforeNothingIsAnswered) {
  const auto ask = [&](const std::string& text) {
    const auto result = run_lost3dsg("query " + quoted(db()) + " " + quoted(text) + " --json");
    EXPECT_EQ(result.status, 0) << result.err;
    return nlohmann::json::parse(result.out);
  };
  if (ask("where is the laptop")["scorer"] != "semantic") GTEST_SKIP() << "no sentence model";
  for (const char* text : {"where is the macbook", "where is the notebook computer"}) {
    const nlohmann::json answer = ask(text);
    ASSERT_FALSE(answer["results"].empty()) << text;
    EXPECT_EQ(answer["results"][0]["label"], "laptop") << text;
  }
  const nlohmann::json none = ask("where is the xylophone");
  EXPECT_TRUE(none["results"].empty());
  EXPECT_EQ(none["unmatched"][0]["word"], "xylophone") << none.dump();
}

TEST_F(QueryCli, NothingFoundIsStillSuccess) {
  const auto result = query("what is on the sofa", "--json");
  EXPECT_EQ(result.status, 0) << result.err;
  EXPECT_EQ(nlohmann::json::parse(result.out)["results"], nlohmann::json::array());
}

TEST_F(QueryCli, RefusedQueriesExitOneWithACaret) {
  auto result = query("wher is the hammer");
  EXPECT_EQ(result.status, 1);
  EXPECT_EQ(result.out, "");
  EXPECT_THAT(result.err, HasSubstr("lost3dsg: query: unknown word 'wher'"));
  EXPECT_THAT(result.err, HasSubstr("\n  ^^^^\n"));
  EXPECT_THAT(result.err, HasSubstr("did you mean: where is the hammer"));

  result = query("where is the mug at revision 99");
  EXPECT_EQ(result.status, 1);
  EXPECT_THAT(result.err, HasSubstr("revision 99 does not exist"));

  result = query(std::string(5000, 'a'));
  EXPECT_EQ(result.status, 1);
  EXPECT_THAT(result.err, HasSubstr("too long"));
  EXPECT_LT(result.err.size(), 200u) << "refused input is not echoed";

  result = query("where is \x01\x02 the mug");
  EXPECT_EQ(result.status, 1);
  EXPECT_THAT(result.err, HasSubstr("binary input refused"));

  result = query("where is \xff\xfe");
  EXPECT_EQ(result.status, 1);
  EXPECT_THAT(result.err, HasSubstr("invalid UTF-8"));
}

TEST_F(QueryCli, RevisionOptionsApplyUnlessTheTextSaysOtherwise) {
  auto result = query("list objects", "--json --at-seq 3");
  ASSERT_EQ(result.status, 0) << result.err;
  EXPECT_EQ(nlohmann::json::parse(result.out)["revision"], 4);
  result = query("list objects", "--json --at-revision 2");
  EXPECT_EQ(nlohmann::json::parse(result.out)["revision"], 2);
  // The text and the option may both say when if they mean one revision (issue #17).
  result = query("list objects at seq 3", "--json --at-seq 3");
  ASSERT_EQ(result.status, 0) << result.err;
  EXPECT_EQ(nlohmann::json::parse(result.out)["revision"], 4);
  result = query("list objects at seq 3", "--at-revision 2");
  EXPECT_EQ(result.status, 2);
  EXPECT_THAT(result.err, HasSubstr("the text says 'at seq 3' (revision 4) but --at-revision 2 "
                                    "means revision 2"));
  result = query("list objects", "--limit 0");
  EXPECT_EQ(result.status, 2);
  EXPECT_THAT(result.err, HasSubstr("a whole number of at least 1, not '0'"));
  result = query("list objects", "--at-seq 3 --at-revision 2");
  EXPECT_EQ(result.status, 2);
  result = query("list objects", "--at-revision 99");
  EXPECT_EQ(result.status, 1);
  EXPECT_THAT(result.err, HasSubstr("revision 99 does not exist"));
}

TEST_F(QueryCli, HistoryIsAShortcut) {
  const auto result =
      run_lost3dsg("history " + quoted(db()) + " 'the bottle' --json --scorer lexical");
  ASSERT_EQ(result.status, 0) << result.err;
  const nlohmann::json answer = nlohmann::json::parse(result.out);
  EXPECT_EQ(answer["form"], "history");
  EXPECT_EQ(answer["results"][0]["label"], "bottle");
  EXPECT_FALSE(answer["results"][0]["history"].empty());
}

TEST_F(QueryCli, QueriesNeverChangeTheFile) {
  const std::string before = testing::read_file(db());
  for (const char* text : {"list objects", "history of the hammer", "changes since revision 0",
                           "why was the tape removed"})
    EXPECT_EQ(query(text).status, 0) << text;
  EXPECT_EQ(testing::read_file(db()), before);
}

TEST_F(QueryCli, ShellReadsPipedLinesWithoutPrompts) {
  const auto result = shell(".mode json\nwhere is the red hammer\n.at 2\nlist rooms\n.quit\n");
  ASSERT_EQ(result.status, 0) << result.err;
  EXPECT_THAT(result.out, Not(HasSubstr("lost3dsg>")));
  std::istringstream lines(result.out);
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ(line, "mode json");
  std::getline(lines, line);
  EXPECT_EQ(nlohmann::json::parse(line)["revision"], 11);
  std::getline(lines, line);
  EXPECT_EQ(line, "answering for revision 2");
  std::getline(lines, line);
  const nlohmann::json rooms = nlohmann::json::parse(line);
  EXPECT_EQ(rooms["revision"], 2);
  EXPECT_EQ(rooms["results"].size(), 2u);
}

TEST_F(QueryCli, ShellReportsFailedLinesAndKeepsGoing) {
  const std::string before = testing::read_file(db());
  const auto result =
      shell("wher is the mug\n.sql DELETE FROM nodes\n.sql SELECT count(*) AS n FROM nodes\n");
  EXPECT_EQ(result.status, 1);
  EXPECT_THAT(result.err, HasSubstr("did you mean: where is the mug"));
  EXPECT_THAT(result.err, HasSubstr(".sql is read-only"));
  EXPECT_THAT(result.out, HasSubstr("(1 row)"));
  EXPECT_EQ(testing::read_file(db()), before);
}

TEST_F(QueryCli, ShellRefusesOverlongPipedLines) {
  const auto result = shell(std::string(100 * 1024, 'x') + "\nlist rooms\n");
  EXPECT_EQ(result.status, 1);
  EXPECT_THAT(result.err, HasSubstr("longer than"));
  EXPECT_THAT(result.out, HasSubstr("kitchen")) << "the next line still runs";
}

//! Reads from `fd` until `wanted` appears or 10 s pass; returns everything read.
std::string read_until(int fd, const std::string& wanted) {
  std::string seen;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (seen.find(wanted) == std::string::npos && std::chrono::steady_clock::now() < deadline) {
    pollfd poller{fd, POLLIN, 0};
    if (poll(&poller, 1, 100) <= 0) continue;
    char buffer[4096];
    const ssize_t n = read(fd, buffer, sizeof buffer);
    if (n <= 0) break;
    seen.append(buffer, static_cast<std::size_t>(n));
  }
  return seen;
}

TEST_F(QueryCli, ShellOnATerminalPromptsAndKeepsHistory) {
  int terminal = -1;
  const std::string& binary = testing::lost3dsg_binary();
  const pid_t child = forkpty(&terminal, nullptr, nullptr, nullptr);
  ASSERT_GE(child, 0);
  if (child == 0) {
    setenv("HOME", dir_.path().c_str(), 1);
    setenv("TERM", "dumb", 1);
    execl(binary.c_str(), binary.c_str(), "shell", db().c_str(), "--scorer", "lexical",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  const std::string banner = read_until(terminal, "lost3dsg> ");
  EXPECT_THAT(banner, HasSubstr("head revision 11"));
  EXPECT_THAT(banner, HasSubstr("lost3dsg> "));
  const std::string line = "list rooms\n";
  ASSERT_EQ(write(terminal, line.data(), line.size()), static_cast<ssize_t>(line.size()));
  const std::string answer = read_until(terminal, "office");
  EXPECT_THAT(answer, HasSubstr("kitchen"));
  const std::string at = ".at 4\n";
  ASSERT_EQ(write(terminal, at.data(), at.size()), static_cast<ssize_t>(at.size()));
  EXPECT_THAT(read_until(terminal, "lost3dsg@4> "), HasSubstr("lost3dsg@4> "));
  const std::string quit = ".quit\n";
  ASSERT_EQ(write(terminal, quit.data(), quit.size()), static_cast<ssize_t>(quit.size()));
  read_until(terminal, "\x04");  // drain until the child closes the terminal
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  close(terminal);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  EXPECT_THAT(testing::read_file(dir_ / ".lost3dsg_history"), HasSubstr("list rooms"));
}

}  // namespace
}  // namespace lost3dsg
