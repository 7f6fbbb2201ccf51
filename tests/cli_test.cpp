// End-to-end tests through the lost3dsg binary, as a user runs it.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "engine/store/store.h"
#include "tests/support/end_to_end.h"
#include "tests/support/test_support.h"

namespace lost3dsg {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using testing::quoted;
using testing::read_lines;
using testing::run_command;
using testing::run_lost3dsg;
using testing::TempDir;

const std::string kExample = std::string(LOST3DSG_SOURCE_DIR) + "/examples/paper_scene.jsonl";

nlohmann::json export_json(const std::filesystem::path& db, const std::string& extra = "") {
  auto result = run_lost3dsg("export " + quoted(db) + " --format json --provenance " + extra);
  EXPECT_EQ(result.status, 0) << result.err;
  return nlohmann::json::parse(result.out);
}

TEST(Cli, ExampleIngestsAndExports) {
  TempDir dir;
  auto ingest = run_lost3dsg("ingest " + quoted(dir / "scene.db") + " " + quoted(kExample));
  ASSERT_EQ(ingest.status, 0) << ingest.err;
  EXPECT_THAT(ingest.err, HasSubstr("0 rejected"));
  EXPECT_THAT(ingest.err, Not(HasSubstr("\r"))) << "no progress line when stderr is not a terminal";
  nlohmann::json scene = export_json(dir / "scene.db");
  EXPECT_EQ(scene["format"], "lost3dsg.scene/1");
  EXPECT_EQ(scene["seq"], 6);
  ASSERT_EQ(scene["rooms"].size(), 1u);
  EXPECT_EQ(scene["rooms"][0]["name"], "lab");
}

TEST(Cli, VerboseIngestPrintsEveryEventAndEveryDetectionThatWaits) {
  TempDir dir;
  const std::string frame =
      R"({"type": "frame", "seq": 1, "stamp": 1.0, "mode": "tracking", "detections": [)"
      R"({"label": "mug", "color": "red", "min": [0, 0, 0], "max": [0.1, 0.1, 0.1], "confidence": 0.9},)"
      R"({"label": "apple", "color": "red", "min": [2, 0, 0], "max": [2.1, 0.1, 0.1], "confidence": 0.4}]})";
  testing::write_file(dir / "frames.jsonl", frame + "\n");
  auto ingest = run_lost3dsg("ingest --verbose " + quoted(dir / "scene.db") + " " +
                             quoted(dir / "frames.jsonl"));
  ASSERT_EQ(ingest.status, 0) << ingest.err;
  EXPECT_THAT(ingest.out, HasSubstr("rev 1 seq 1: spawn     #1 mug: "));
  EXPECT_THAT(
      ingest.out,
      HasSubstr("rev 1 seq 1: pending   apple (confidence 0.40): waits for a second sighting"));
}

TEST(Cli, ExportAtEverySeqEqualsTheStateRightAfterThatFrame) {
  TempDir dir;
  const auto full = dir / "full.db";
  ASSERT_EQ(run_lost3dsg("ingest -q " + quoted(full) + " " + quoted(kExample)).status, 0);
  const std::vector<std::string> lines = read_lines(kExample);
  for (std::size_t n = 1; n <= lines.size(); ++n) {
    nlohmann::json line = nlohmann::json::parse(lines[n - 1]);
    if (line["type"] != "frame") continue;
    // A fresh database that has seen exactly the lines up to this frame.
    std::string prefix;
    for (std::size_t i = 0; i < n; ++i) prefix += lines[i] + "\n";
    const auto partial = dir / ("prefix" + std::to_string(n) + ".db");
    testing::write_file(dir / "prefix.jsonl", prefix);
    ASSERT_EQ(
        run_lost3dsg("ingest -q " + quoted(partial) + " " + quoted(dir / "prefix.jsonl")).status,
        0);
    const std::string seq = std::to_string(line["seq"].get<int>());
    EXPECT_EQ(export_json(full, "--at-seq " + seq), export_json(partial)) << "seq " << seq;
    const std::string rev = std::to_string(export_json(partial)["revision"].get<int>());
    EXPECT_EQ(export_json(full, "--at-revision " + rev), export_json(partial)) << "rev " << rev;
  }
}

TEST(Cli, ReplayingAFileChangesNothing) {
  TempDir dir;
  const auto db = dir / "scene.db";
  ASSERT_EQ(run_lost3dsg("ingest -q " + quoted(db) + " " + quoted(kExample)).status, 0);
  const nlohmann::json first = export_json(db);
  auto again = run_lost3dsg("ingest -q " + quoted(db) + " " + quoted(kExample));
  EXPECT_EQ(again.status, 0) << again.err;
  EXPECT_THAT(again.err, HasSubstr("0 applied (no new revision), 6 duplicates skipped"));
  EXPECT_EQ(export_json(db), first);
}

TEST(Cli, RejectedLinesAreReportedAndTheRestIsApplied) {
  TempDir dir;
  const auto input = dir / "bad.jsonl";
  testing::write_file(
      input,
      R"({"type": "frame", "seq": 1, "stamp": 1, "detections": [{"label": "mug", "min": [0,0,0], "max": [0.1,0.1,0.1]}]})"
      "\n"
      R"({"type": "frame", "seq": 2, "stamp": 2, "detections": [{"label": "mug", "min": [0,0,0], "max": [0.1,-0.1,0.1]}]})"
      "\n"
      "{not json\n"
      "\n"
      R"({"type": "frame", "seq": 3, "stamp": 3, "detections": []})"
      "\n");
  const auto db = dir / "scene.db";
  auto result = run_lost3dsg("ingest " + quoted(db) + " " + quoted(input));
  EXPECT_EQ(result.status, 1);
  EXPECT_THAT(result.err, HasSubstr("line 2: detections[0].max: max is below min on axis y"));
  EXPECT_THAT(result.err, HasSubstr("(value: [0.1,-0.1,0.1])"));
  EXPECT_THAT(result.err, HasSubstr("line 3: not valid JSON"));
  EXPECT_THAT(result.err, HasSubstr("2 applied"));
  EXPECT_THAT(result.err, HasSubstr("2 rejected"));
  EXPECT_EQ(export_json(db)["seq"], 3);
  Store store = Store::open(db, OpenMode::kReadOnly);
  auto letters = store.db().prepare("SELECT line_no, field FROM dead_letters ORDER BY line_no");
  ASSERT_TRUE(letters.step());
  EXPECT_EQ(letters.column_int(0), 2);
  EXPECT_EQ(letters.column_text(1), "detections[0].max");
  ASSERT_TRUE(letters.step());
  EXPECT_EQ(letters.column_int(0), 3);
  EXPECT_FALSE(letters.step());

  // Replayed, the file applies nothing, rejects the same lines, and records no letter twice.
  auto again = run_lost3dsg("ingest " + quoted(db) + " " + quoted(input));
  EXPECT_EQ(again.status, 1);
  EXPECT_THAT(again.err, HasSubstr("2 rejected"));
  EXPECT_EQ(testing::query_int(db, "SELECT count(*) FROM dead_letters"), 2);
}

TEST(Cli, ReadsStandardInput) {
  TempDir dir;
  auto result = run_command("cat " + quoted(kExample) + " | " + quoted(testing::lost3dsg_binary()) +
                            " ingest -q " + quoted(dir / "scene.db") + " -");
  EXPECT_EQ(result.status, 0) << result.err;
  EXPECT_EQ(export_json(dir / "scene.db")["seq"], 6);
}

TEST(Cli, RefusesAFileThatIsNotOurDatabaseWithoutTouchingIt) {
  TempDir dir;
  const auto notes = dir / "notes.txt";
  testing::write_file(notes, "shopping list: milk, eggs\n");
  auto result = run_lost3dsg("ingest " + quoted(notes) + " " + quoted(kExample));
  EXPECT_EQ(result.status, 1);
  EXPECT_THAT(result.err, HasSubstr("not a lost3dsg database"));
  EXPECT_EQ(testing::read_file(notes), "shopping list: milk, eggs\n");
  EXPECT_EQ(run_lost3dsg("export " + quoted(notes) + " --format json").status, 1);
}

// A database in a folder this user cannot write: readers answer (SQLite cannot create its -shm
// file there, so the file is read as immutable), and a writer is refused in words. As root,
// whom permissions do not stop, the commands run as nobody (setpriv); skipped where nobody
// cannot run the build (a checkout in a private folder).
TEST(Cli, ADatabaseInAReadOnlyFolderIsReadAndWritersAreRefusedInWords) {
  namespace fs = std::filesystem;
  TempDir dir;
  fs::permissions(dir.path(), fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                                  fs::perms::others_read | fs::perms::others_exec);
  const fs::path shelf = dir / "shelf", open_folder = dir / "open";
  fs::create_directory(shelf);
  fs::create_directory(open_folder);
  fs::permissions(open_folder, fs::perms::all);
  ASSERT_EQ(run_lost3dsg("ingest -q " + quoted(shelf / "scene.db") + " " + quoted(kExample)).status,
            0);
  fs::copy_file(shelf / "scene.db", open_folder / "scene.db");
  fs::permissions(open_folder / "scene.db", fs::perms::all);
  fs::permissions(shelf, fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read |
                             fs::perms::group_exec | fs::perms::others_read |
                             fs::perms::others_exec);
  std::string as_user = quoted(testing::lost3dsg_binary());
  if (geteuid() == 0) as_user = "setpriv --reuid=65534 --regid=65534 --clear-groups " + as_user;
  const std::string question = " 'where is the hammer'";
  const auto probe = run_command(as_user + " query " + quoted(open_folder / "scene.db") + question);
  if (probe.status != 0) GTEST_SKIP() << "this user cannot run the build: " << probe.err;

  const auto query = run_command(as_user + " query " + quoted(shelf / "scene.db") + question);
  EXPECT_EQ(query.status, 0) << query.err;
  EXPECT_EQ(query.out, probe.out);
  const auto ingest =
      run_command(as_user + " ingest " + quoted(shelf / "scene.db") + " " + quoted(kExample));
  EXPECT_EQ(ingest.status, 1);
  EXPECT_THAT(ingest.err, HasSubstr("the folder is read-only for this user"));
  fs::permissions(shelf, fs::perms::owner_all);
}

// `lost3dsg check`: a database the engine wrote is sound (exit 0); a broken invariant is named
// with its check (exit 1), as text and as JSON.
TEST(Cli, CheckFindsAnIngestedDatabaseSoundAndNamesABrokenInvariant) {
  TempDir dir;
  const auto db = dir / "scene.db";
  ASSERT_EQ(run_lost3dsg("ingest -q " + quoted(db) + " " + quoted(kExample)).status, 0);
  auto result = run_lost3dsg("check " + quoted(db));
  EXPECT_EQ(result.status, 0) << result.out << result.err;
  EXPECT_THAT(result.out, HasSubstr(": ok ("));
  {
    Store store = Store::open(db, OpenMode::kExisting);
    store.db().exec("PRAGMA foreign_keys = OFF");
    store.db().exec(
        "DELETE FROM events WHERE kind = 'spawn' AND node_id = (SELECT min(id) FROM "
        "nodes WHERE layer = 'object')");
  }
  result = run_lost3dsg("check " + quoted(db));
  EXPECT_EQ(result.status, 1);
  EXPECT_THAT(result.out, HasSubstr(": events: node "));
  result = run_lost3dsg("check " + quoted(db) + " --json");
  EXPECT_EQ(nlohmann::json::parse(result.out)["ok"], false);
}

TEST(Cli, ExitStatusesFollowTheSpec) {
  TempDir dir;
  const auto db = dir / "scene.db";
  ASSERT_EQ(run_lost3dsg("ingest -q " + quoted(db) + " " + quoted(kExample)).status, 0);
  EXPECT_EQ(run_lost3dsg("--help").status, 0);
  EXPECT_EQ(run_lost3dsg("export --help").status, 0);
  EXPECT_EQ(run_lost3dsg("ingest --help").status, 0);
  EXPECT_EQ(run_lost3dsg("").status, 2) << "a subcommand is required";
  EXPECT_EQ(run_lost3dsg("export " + quoted(db) + " --format xml").status, 2);
  EXPECT_EQ(run_lost3dsg("export " + quoted(db) + " --at-seq 1 --at-revision 1").status, 2);
  auto missing = run_lost3dsg("export " + quoted(db) + " --at-revision 999");
  EXPECT_EQ(missing.status, 1);
  EXPECT_THAT(missing.err, HasSubstr("revision 999 does not exist"));
  auto early = run_lost3dsg("export " + quoted(db) + " --at-seq 0");
  EXPECT_EQ(early.status, 1);
  EXPECT_THAT(early.err, HasSubstr("no frame with seq <= 0"));
}

TEST(Cli, AMisspeltCommandIsAUsageErrorThatNamesTheNearestCommand) {
  auto misspelt = run_lost3dsg("quer db \"where is the mug\"");
  EXPECT_EQ(misspelt.status, 2);
  EXPECT_THAT(misspelt.err, HasSubstr("unknown command 'quer' (did you mean 'query'?)"));
  auto unlike = run_lost3dsg("frobnicate");
  EXPECT_EQ(unlike.status, 2);
  EXPECT_THAT(unlike.err, HasSubstr("unknown command 'frobnicate'"));
  EXPECT_THAT(unlike.err, Not(HasSubstr("did you mean")));
}

TEST(Cli, AMissingDatabaseIsRejectedInputForEveryReadingCommand) {
  TempDir dir;
  const std::string missing = quoted(dir / "nothing.db");
  for (const std::string& command :
       {"query " + missing + " \"where is the mug\"", "export " + missing,
        "history " + missing + " mug", "shell " + missing + " </dev/null"}) {
    auto result = run_lost3dsg(command);
    EXPECT_EQ(result.status, 1) << command;
    EXPECT_THAT(result.err, HasSubstr("nothing.db: no such database")) << command;
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "nothing.db")) << "no reader creates the file";
}

TEST(Cli, VersionIsTheProjectVersion) {
  auto version = run_lost3dsg("--version");
  EXPECT_EQ(version.status, 0) << version.err;
  EXPECT_EQ(version.out, "lost3dsg " LOST3DSG_VERSION "\n");
}

// Writes a long stream: many frames of many detections, so that an ingest can be killed midway.
void write_long_stream(const std::filesystem::path& path, int frames, int per_frame) {
  std::ostringstream out;
  out << R"({"type": "map", "rooms": [{"name": "hall", "min": [0,0,0], "max": [100,100,3]}]})"
      << '\n';
  for (int seq = 1; seq <= frames; ++seq) {
    out << R"({"type": "frame", "seq": )" << seq << R"(, "stamp": )" << seq
        << R"(, "detections": [)";
    for (int i = 0; i < per_frame; ++i) {
      double x = i * 2.0 + (seq % 7) * 0.01;
      out << (i ? "," : "") << R"({"label": "box)" << i << R"(", "min": [)" << x
          << ",1,0], \"max\": [" << x + 0.3 << ",1.3,0.3]}";
    }
    out << "]}\n";
  }
  testing::write_file(path, out.str());
}

TEST(Cli, KillDuringIngestLeavesTheLastCommittedRevision) {
  TempDir dir;
  const auto input = dir / "long.jsonl";
  write_long_stream(input, 3000, 12);
  const auto db = dir / "scene.db";
  const std::string& binary = testing::lost3dsg_binary();
  pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    freopen("/dev/null", "w", stderr);
    execl(binary.c_str(), binary.c_str(), "ingest", "-q", db.c_str(), input.c_str(), nullptr);
    _exit(127);
  }
  // Kill it once some revisions are committed, mid-stream.
  std::int64_t seen = 0;
  for (int attempt = 0; attempt < 600 && seen < 40; ++attempt) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    try {
      seen = Store::open(db, OpenMode::kReadOnly).head_revision();
    } catch (const std::exception&) {  // not created yet
    }
  }
  kill(child, SIGKILL);
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the ingest finished before it could be killed";

  {
    Store store = Store::open(db, OpenMode::kExisting);
    auto check = store.db().prepare("PRAGMA integrity_check");
    ASSERT_TRUE(check.step());
    EXPECT_EQ(check.column_text(0), "ok");
    const std::int64_t head = store.head_revision();
    EXPECT_GE(head, seen);
    auto beyond = store.db().prepare(
        "SELECT (SELECT count(*) FROM node_versions WHERE rev_from > ?1) + "
        "(SELECT count(*) FROM observations WHERE rev > ?1) + "
        "(SELECT count(*) FROM events WHERE rev > ?1)");
    beyond.bind(1, head);
    beyond.step();
    EXPECT_EQ(beyond.column_int(0), 0);
  }
  // Resuming the same file applies exactly what is missing.
  ASSERT_EQ(run_lost3dsg("ingest -q " + quoted(db) + " " + quoted(input)).status, 0);
  const auto clean = dir / "clean.db";
  ASSERT_EQ(run_lost3dsg("ingest -q " + quoted(clean) + " " + quoted(input)).status, 0);
  EXPECT_EQ(export_json(db), export_json(clean));
}

}  // namespace
}  // namespace lost3dsg
