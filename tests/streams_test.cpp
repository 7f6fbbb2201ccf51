// End-to-end tests of streams as robots send them (docs/ingest-format.md): which mode a frame runs
// in, one writer at a time, and a restart that continues exactly where the first run stopped.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sstream>

#include "engine/store/store.h"
#include "tests/support/end_to_end.h"
#include "tests/support/test_support.h"

namespace lost3dsg {
namespace {

using testing::export_text;
using ::testing::HasSubstr;
using testing::kDistinctFrames;
using testing::kFrameRevisions;
using ::testing::Not;
using testing::query_int;
using testing::quoted;
using testing::run_command;
using testing::run_lost3dsg;
using testing::TempDir;

// The example's camera, looking at the workbench (x 2..3.3, y 1..1.8) from (1.2, 1.4, 1.3).
const std::string kCamera =
    R"("camera": {"position": [1.2, 1.4, 1.3], "orientation": [-0.585532, 0.585532, -0.396424, 0.396424]})";
const std::string kMap =
    R"({"type": "map", "rooms": [{"name": "lab", "min": [0, 0, 0], "max": [6, 5, 3]}]})";
const std::string kMug =
    R"({"label": "mug", "color": "red", "material": "ceramic", "description": "red ceramic mug",)"
    R"( "min": [2.4, 1.3, 0.75], "max": [2.5, 1.4, 0.85], "confidence": 0.95})";

std::string frame(std::int64_t seq, const std::string& source, const std::string& mode_field,
                  const std::string& detections) {
  return R"({"type": "frame", "seq": )" + std::to_string(seq) + R"(, "stamp": )" +
         std::to_string(1765650000 + seq) + R"(, "source": ")" + source + "\", " + mode_field +
         kCamera + R"(, "detections": [)" + detections + "]}";
}

std::string join(const std::vector<std::string>& lines) {
  std::string text;
  for (const std::string& line : lines) text += line + "\n";
  return text;
}

// The stream of the report: exploration set by the frames' field, tracking by a `mode` line
// without `source`, then frames of the named source without a `mode` field.
TEST(Streams, AModeLineWithoutSourceSwitchesANamedSourceToTracking) {
  TempDir dir;
  std::vector<std::string> lines = {kMap, frame(1, "tiago-1", R"("mode": "exploration", )", kMug),
                                    frame(2, "tiago-1", "", kMug),
                                    R"({"type": "mode", "mode": "tracking"})"};
  for (int seq = 28; seq < 34; ++seq) lines.push_back(frame(seq, "tiago-1", "", ""));
  testing::write_file(dir / "stream.jsonl", join(lines));
  const auto db = dir / "scene.db";
  auto ingest = run_lost3dsg("ingest -v " + quoted(db) + " " + quoted(dir / "stream.jsonl"));
  ASSERT_EQ(ingest.status, 0) << ingest.err;
  EXPECT_THAT(ingest.err, HasSubstr("stream.jsonl: tiago-1: 2 exploration, 6 tracking"));
  EXPECT_THAT(ingest.out, HasSubstr("line 4: mode of source tiago-1: exploration -> tracking"));
  EXPECT_THAT(ingest.out,
              HasSubstr("line 4: mode of sources not seen yet: exploration -> tracking"));
  // The mug was in view and not detected in tracking frames: removed.
  EXPECT_THAT(ingest.out, HasSubstr("remove    #2 mug: in view and not detected"));
  EXPECT_EQ(query_int(db, "SELECT count(*) FROM nodes WHERE label = 'mug' AND state = 'removed'"),
            1);

  const std::string before = export_text(db);
  auto replay = run_lost3dsg("ingest " + quoted(db) + " " + quoted(dir / "stream.jsonl"));
  ASSERT_EQ(replay.status, 0) << replay.err;
  EXPECT_THAT(replay.err, HasSubstr("0 applied (no new revision), 8 duplicates skipped"));
  EXPECT_EQ(export_text(db), before);
  EXPECT_EQ(query_int(db, "SELECT count(*) FROM sources WHERE mode = 'tracking'"), 1);
}

TEST(Streams, AModeLineWithSourceSwitchesThatSourceAlone) {
  TempDir dir;
  const std::vector<std::string> lines = {
      frame(1, "a", "", ""),
      frame(1, "b", "", ""),
      R"({"type": "mode", "mode": "tracking", "source": "a"})",
      frame(2, "a", "", ""),
      frame(2, "b", "", ""),
      frame(1, "c", "", ""),  // first seen after a line naming another source: exploration
      R"({"type": "mode", "mode": "tracking"})",
      frame(1, "d", "", ""),  // first seen after a line without source: tracking
      frame(3, "b", "", ""),
      R"({"type": "mode", "mode": "exploration", "source": "b"})",
      frame(4, "b", "", ""),
      frame(3, "a", "", "")};
  testing::write_file(dir / "stream.jsonl", join(lines));
  auto ingest =
      run_lost3dsg("ingest " + quoted(dir / "scene.db") + " " + quoted(dir / "stream.jsonl"));
  ASSERT_EQ(ingest.status, 0) << ingest.err;
  EXPECT_THAT(ingest.err, HasSubstr(": a: 1 exploration, 2 tracking"));
  EXPECT_THAT(ingest.err, HasSubstr(": b: 3 exploration, 1 tracking"));
  EXPECT_THAT(ingest.err, HasSubstr(": c: 1 exploration, 0 tracking"));
  EXPECT_THAT(ingest.err, HasSubstr(": d: 0 exploration, 1 tracking"));
}

// Two ingests of one file into one new database, started together: every frame is applied once,
// whichever wins; the other is refused naming the writer, or (with --wait) finds every frame
// applied already.
TEST(Streams, TwoWritersStartedTogetherNeverApplyAFrameTwice) {
  TempDir dir;
  ASSERT_EQ(run_lost3dsg("sim --level 1 --seed 3 --out " + quoted(dir.path())).status, 0);
  const std::string stream = quoted(dir / "frames.jsonl");
  for (const std::string wait : {"", "--wait 120 "}) {
    const auto db = dir / ("scene" + std::to_string(wait.size()) + ".db");
    const std::string one =
        quoted(testing::lost3dsg_binary()) + " ingest -q " + wait + quoted(db) + " " + stream;
    auto both = run_command("(" + one + " 2>" + quoted(dir / "err1") + "; echo $? >" +
                            quoted(dir / "rc1") + ") & (" + one + " 2>" + quoted(dir / "err2") +
                            "; echo $? >" + quoted(dir / "rc2") + ") & wait");
    ASSERT_EQ(both.status, 0);
    const std::string rc1 = testing::read_file(dir / "rc1"), rc2 = testing::read_file(dir / "rc2");
    const std::string errors = testing::read_file(dir / "err1") + testing::read_file(dir / "err2");
    const std::int64_t frames = query_int(db, kFrameRevisions);
    EXPECT_GT(frames, 40);
    EXPECT_EQ(frames, query_int(db, kDistinctFrames)) << errors;
    if (wait.empty()) {
      // Refused, or one ran after the other had finished (all duplicates).
      if (rc1 != rc2) {
        EXPECT_THAT(errors, HasSubstr("holds it (lock file")) << errors;
        EXPECT_THAT(errors, HasSubstr("the writer pid ")) << errors;
      }
    } else {
      EXPECT_EQ(rc1, "0\n") << errors;
      EXPECT_EQ(rc2, "0\n") << errors;
    }
    EXPECT_THAT(errors, Not(HasSubstr("already exists")));
    EXPECT_THAT(errors, Not(HasSubstr("duplicate column")));
  }
}

TEST(Streams, ASecondWriterIsRefusedNamingTheHolderOrWaitsForIt) {
  TempDir dir;
  const auto db = dir / "scene.db";
  testing::write_file(dir / "stream.jsonl", join({kMap}));
  {
    Store holder = Store::open(db, OpenMode::kCreate);  // this process holds the lock
    auto refused = run_lost3dsg("ingest " + quoted(db) + " " + quoted(dir / "stream.jsonl"));
    EXPECT_EQ(refused.status, 1);
    EXPECT_THAT(refused.err, HasSubstr("the writer pid " + std::to_string(getpid()) + " holds it"));
    auto waited =
        run_lost3dsg("ingest --wait 0.3 " + quoted(db) + " " + quoted(dir / "stream.jsonl"));
    EXPECT_EQ(waited.status, 1);
    EXPECT_THAT(waited.err, HasSubstr("waiting for the writer pid " + std::to_string(getpid())));
    EXPECT_THAT(waited.err, HasSubstr("waited 0.3 s"));
    // Readers need no lock.
    EXPECT_EQ(run_lost3dsg("export " + quoted(db) + " --format json").status, 0);
  }
  EXPECT_EQ(query_int(db, "SELECT count(*) FROM revisions"), 0)
      << "the refused writers wrote nothing";
  auto after = run_lost3dsg("ingest " + quoted(db) + " " + quoted(dir / "stream.jsonl"));
  EXPECT_EQ(after.status, 0) << after.err;
  EXPECT_EQ(query_int(db, "SELECT count(*) FROM revisions"), 1);
}

// A line the store refuses is a dead letter like a malformed one, and the frames after it are
// applied: no line stops the stream for good. Two rooms of one name once broke the store's unique
// names; the parser now refuses them with the field, and a trigger stands in for the store.
TEST(Streams, ALineTheStoreRefusesIsADeadLetterAndTheStreamGoesOn) {
  TempDir dir;
  const std::string twins =
      R"({"type": "map", "rooms": [{"name": "lab", "min": [0, 0, 0], "max": [3, 5, 3]},)"
      R"( {"name": "lab", "min": [3, 0, 0], "max": [6, 5, 3]}]})";
  testing::write_file(dir / "stream.jsonl",
                      join({frame(1, "a", "", kMug), twins, kMap, frame(2, "a", "", kMug)}));
  const auto db = dir / "scene.db";
  {
    Store store = Store::open(db, OpenMode::kCreate);
    store.db().exec(
        "CREATE TRIGGER refuse_rooms BEFORE INSERT ON nodes WHEN NEW.layer = 'room' "
        "BEGIN SELECT RAISE(ABORT, 'rooms refused by the test'); END");
  }
  auto ingest = run_lost3dsg("ingest " + quoted(db) + " " + quoted(dir / "stream.jsonl"));
  EXPECT_EQ(ingest.status, 1) << "rejected lines";
  EXPECT_THAT(ingest.err, HasSubstr("line 2: rooms[1].name: names the same room as entry 0"));
  EXPECT_THAT(ingest.err, HasSubstr("line 3: could not be applied: "));
  EXPECT_EQ(query_int(db, kFrameRevisions), 2);
  EXPECT_EQ(query_int(db,
                      "SELECT count(*) FROM dead_letters WHERE line_no = 2 AND error LIKE "
                      "'%rooms[1].name%'"),
            1);
  EXPECT_EQ(query_int(db,
                      "SELECT count(*) FROM dead_letters WHERE line_no = 3 AND error LIKE "
                      "'%rooms refused by the test%'"),
            1);
  EXPECT_EQ(query_int(db, "SELECT count(*) FROM nodes WHERE layer = 'room'"), 0)
      << "the refused map changed nothing";
}

// Every class of hostile line the review found, each between two good frames: each is a dead
// letter with its field, and the good frames around it are applied (a line never stops the
// stream, nor makes it hang: the big box and the crowd once took minutes, the crowd O(n^3)).
TEST(Streams, EveryHostileLineIsADeadLetterBetweenGoodFramesThatApply) {
  TempDir dir;
  std::string crowd;
  for (int i = 0; i < 1001; ++i) crowd += std::string(i ? ", " : "") + kMug;
  const std::string shelf = R"({"label": "shelf", "min": [0, 0, 0], "max": [0.7, 0.8, 10000]})";
  const std::vector<std::pair<std::string, std::string>> hostile = {
      {R"({"type":"frame","seq":90,"stamp":1,"camera":)" + std::string(100000, '[') +
           std::string(100000, ']') + "}",
       "nested deeper than 64 levels"},
      {R"({"type": "map", "rooms": [{"name": "lab", "min": [0, 0, 0], "max": [3, 5, 3]},)"
       R"( {"name": "lab", "min": [3, 0, 0], "max": [6, 5, 3]}]})",
       "rooms[1].name"},
      {frame(9223372036854775807, "a", "", kMug), "seq: must be within +-2^53"},
      {R"({"type": "frame", "seq": 18446744073709551615, "stamp": 1, "detections": []})",
       "seq: must be an integer below 2^63"},
      {frame(91, "a", "", shelf), "detections[0].max: makes a box of 0.7 x 0.8 x 10000.0 m"},
      {frame(92, "a", "", crowd), "more than max_detections (1000)"},
      {frame(93, "a", "",
             R"({"label": "mug", "description": ")" + std::string(5000, 'd') +
                 R"(", "min": [2.4, 1.3, 0.75], "max": [2.5, 1.4, 0.85]})"),
       "more than max_text_bytes (4096)"},
  };
  std::vector<std::string> lines = {kMap};
  std::int64_t seq = 0;
  for (const auto& [line, error] : hostile) {
    lines.push_back(frame(++seq, "a", "", kMug));
    lines.push_back(line);
  }
  lines.push_back(frame(++seq, "a", "", kMug));
  testing::write_file(dir / "stream.jsonl", join(lines));
  const auto db = dir / "scene.db";
  auto ingest = run_lost3dsg("ingest -q " + quoted(db) + " " + quoted(dir / "stream.jsonl"));
  EXPECT_EQ(ingest.status, 1) << "rejected lines";
  EXPECT_EQ(query_int(db, kFrameRevisions), seq) << "every good frame applied";
  EXPECT_EQ(query_int(db, "SELECT count(*) FROM dead_letters"),
            static_cast<std::int64_t>(hostile.size()));
  for (std::size_t i = 0; i < hostile.size(); ++i) {
    const std::int64_t line_no = 3 + 2 * static_cast<std::int64_t>(i);
    EXPECT_THAT(ingest.err, HasSubstr("line " + std::to_string(line_no) + ": "));
    EXPECT_EQ(query_int(db, "SELECT count(*) FROM dead_letters WHERE line_no = " +
                                std::to_string(line_no) + " AND instr(error, '" +
                                hostile[i].second + "') > 0"),
              1)
        << hostile[i].second;
  }
  // The next run reads the same lines again: nothing applied twice, no dead letter stored twice.
  ingest = run_lost3dsg("ingest -q " + quoted(db) + " " + quoted(dir / "stream.jsonl"));
  EXPECT_EQ(query_int(db, kFrameRevisions), seq);
  EXPECT_EQ(query_int(db, "SELECT count(*) FROM dead_letters"),
            static_cast<std::int64_t>(hostile.size()));
}

// A restart continues exactly where the stream stopped: the scene, every id and every revision
// are those of an uninterrupted run, wherever the stop fell.
TEST(Streams, ARestartedIngestEndsInTheSameSceneAsAnUninterruptedOne) {
  TempDir dir;
  ASSERT_EQ(run_lost3dsg("sim --level 3 --seed 2 --out " + quoted(dir.path())).status, 0);
  const auto stream = dir / "frames.jsonl";
  std::vector<std::string> lines;
  {
    std::istringstream in(testing::read_file(stream));
    for (std::string line; std::getline(in, line);) lines.push_back(line);
  }
  ASSERT_GT(lines.size(), 100u);
  ASSERT_EQ(run_lost3dsg("ingest -q " + quoted(dir / "whole.db") + " " + quoted(stream)).status, 0);
  const std::string uninterrupted = export_text(dir / "whole.db");
  for (std::size_t stop : {lines.size() / 4, lines.size() / 2, lines.size() * 4 / 5}) {
    const auto db = dir / ("stopped-" + std::to_string(stop) + ".db");
    const std::vector<std::string> head(lines.begin(), lines.begin() + static_cast<long>(stop));
    testing::write_file(dir / "head.jsonl", join(head));
    ASSERT_EQ(run_lost3dsg("ingest -q " + quoted(db) + " " + quoted(dir / "head.jsonl")).status, 0);
    ASSERT_EQ(run_lost3dsg("ingest -q " + quoted(db) + " " + quoted(stream)).status, 0);
    EXPECT_EQ(export_text(db), uninterrupted) << "stopped after line " << stop;
    EXPECT_EQ(query_int(db, "SELECT count(*) FROM observations"),
              query_int(dir / "whole.db", "SELECT count(*) FROM observations"));
  }
}

}  // namespace
}  // namespace lost3dsg
