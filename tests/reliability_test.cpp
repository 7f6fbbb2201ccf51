// The daemon's reliability figures (docs/running-on-a-robot.md, "Reliability"). Each test prints
// its figures on lines starting "figure:". CI runs the short version; the long one, by hand:
//   LOST3DSG_RELIABILITY_FRAMES=2000 LOST3DSG_RELIABILITY_KILLS=200 build/tests/reliability_test
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <thread>

#include "engine/store/scene_reader.h"
#include "engine/store/store.h"
#include "tests/support/end_to_end.h"
#include "tests/support/test_support.h"

namespace lost3dsg {
namespace {

using testing::eventually;
using testing::export_text;
using testing::kDistinctFrames;
using testing::kFrameRevisions;
using testing::query_int;
using testing::quoted;
using testing::read_lines;
using testing::run_lost3dsg;
using testing::TempDir;

std::int64_t knob(const char* name, std::int64_t fallback) {
  const char* value = std::getenv(name);
  return value ? std::atoll(value) : fallback;
}
const std::int64_t kStreamFrames = knob("LOST3DSG_RELIABILITY_FRAMES", 300);
const std::int64_t kKills = knob("LOST3DSG_RELIABILITY_KILLS", 15);

// Level-3 simulated streams of seeds 1, 2, ... one after another, renumbered into one stream of
// at least `frames` frames: one map line, then seqs and stamps that only grow.
std::filesystem::path long_stream(const TempDir& dir, std::int64_t frames) {
  std::string text;
  std::int64_t seq = 0;
  for (int seed = 1; seq < frames; ++seed) {
    const auto sim = dir / ("sim-" + std::to_string(seed));
    EXPECT_EQ(run_lost3dsg("sim --level 3 --seed " + std::to_string(seed) + " --out " + quoted(sim))
                  .status,
              0);
    for (const std::string& line : read_lines(sim / "frames.jsonl")) {
      nlohmann::json value = nlohmann::json::parse(line);
      if (value["type"] == "map") {
        if (seed == 1) text += line + "\n";
        continue;
      }
      value["seq"] = ++seq;
      value["stamp"] = 1765650000.0 + 0.5 * static_cast<double>(seq);
      text += value.dump() + "\n";
    }
  }
  const auto stream = dir / "long.jsonl";
  testing::write_file(stream, text);
  return stream;
}

// Starts `lost3dsg daemon ARGS` (standard input from `input`, standard error to `err`).
pid_t start_daemon(const std::string& args, const std::filesystem::path& input,
                   const std::filesystem::path& err) {
  return testing::start_lost3dsg("daemon " + args, input, err);
}

std::string integrity(const std::filesystem::path& db) {
  Store store = Store::open(db, OpenMode::kReadOnly);
  auto stmt = store.db().prepare("PRAGMA integrity_check");
  return stmt.step() ? stmt.column_text(0) : "no answer";
}

// kill -9 at random moments, restart each time: every frame applied exactly once, the file sound,
// and the scene byte for byte that of an uninterrupted run.
TEST(Reliability, KilledAtRandomAndRestartedTheDaemonEndsInTheUninterruptedScene) {
  TempDir dir;
  const auto stream = long_stream(dir, kStreamFrames);
  const std::int64_t frames = static_cast<std::int64_t>(read_lines(stream).size()) - 1;
  ASSERT_EQ(run_lost3dsg("ingest -q " + quoted(dir / "whole.db") + " " + quoted(stream)).status, 0);
  const auto db = dir / "scene.db";
  const std::string args = "--progress 0 " + quoted(db) + " --input " + quoted(stream);
  std::mt19937 random(7);
  std::uniform_int_distribution<int> delay_ms(50, 500);
  std::int64_t kills = 0, kills_mid_stream = 0;
  const auto start = std::chrono::steady_clock::now();
  while (kills < kKills) {
    const pid_t pid = start_daemon(args, "/dev/null", dir / "err");
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms(random)));
    kill(pid, SIGKILL);
    waitpid(pid, nullptr, 0);
    ++kills;
    const std::int64_t applied = query_int(db, kFrameRevisions);
    kills_mid_stream += applied < frames;
    if (applied == frames) break;  // the rest of the kills would hit an idle daemon
  }
  // The last run, to the end of the stream. It is stopped only once it runs: a SIGTERM before its
  // main() (the kills may have left nothing to apply) ends any program by the signal.
  const pid_t pid = start_daemon(args, "/dev/null", dir / "err");
  ASSERT_TRUE(testing::eventually([&] {
    return testing::read_file(dir / "err").find("(pid " + std::to_string(pid)) != std::string::npos;
  }));
  for (int i = 0; i < 6000 && query_int(db, kFrameRevisions) < frames; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  kill(pid, SIGTERM);
  int status = 0;
  waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("figure: kill -9 loop: %lld frames, %lld kills (%lld mid-stream), %.0f s\n",
              static_cast<long long>(frames), static_cast<long long>(kills),
              static_cast<long long>(kills_mid_stream), seconds);
  EXPECT_EQ(integrity(db), "ok");
  EXPECT_EQ(query_int(db, kFrameRevisions), frames) << "every frame applied";
  EXPECT_EQ(query_int(db, kDistinctFrames), frames) << "none twice";
  EXPECT_EQ(export_text(db), export_text(dir / "whole.db"));
}

// Peak resident memory of a finished child, in MiB.
double peak_mib(const rusage& usage) { return static_cast<double>(usage.ru_maxrss) / 1024.0; }

// Every malformed kind, interleaved with good frames, plus a 50 MB line, 100,000-deep nesting,
// bytes that are not UTF-8 and NUL bytes: every good frame applied, every bad line a dead letter.
TEST(Reliability, BadInputIsRecordedAndNeverStopsTheDaemonNorGrowsItsMemory) {
  TempDir dir;
  const std::vector<std::string> good = read_lines(long_stream(dir, 1));
  std::vector<std::string> bad =
      read_lines(std::filesystem::path(LOST3DSG_TEST_DATA_DIR) / "malformed_lines.jsonl");
  std::string many(R"({"type": "frame", "seq": 1, "stamp": 1, "detections": [)");
  while (many.size() < (50 << 20)) many += "1,";
  bad.push_back(many + "1]}");  // 25 million values in 50 MB
  bad.push_back(std::string(100000, '[') + std::string(100000, ']'));
  bad.push_back("{\"type\": \"frame\", \"seq\": 1, \"stamp\": 1, \"source\": \"\xff\xfe\"}");
  bad.push_back(std::string("{\"type\": \"fr\0me\"}", 17));
  bad.push_back(std::string(70 << 20, 'x'));  // over the line limit: not even kept
  std::string text;
  std::size_t next_bad = 0;
  std::int64_t good_frames = 0;
  for (const std::string& line : good) {
    text += line + "\n";
    good_frames += line.find("\"frame\"") != std::string::npos;
    if (next_bad < bad.size()) text += bad[next_bad++] + "\n";
  }
  while (next_bad < bad.size()) text += bad[next_bad++] + "\n";
  testing::write_file(dir / "mixed.jsonl", text);
  const auto db = dir / "scene.db";
  const pid_t pid = start_daemon(quoted(db) + " --input -", dir / "mixed.jsonl", dir / "err");
  int status = 0;
  rusage usage{};
  wait4(pid, &status, 0, &usage);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << testing::read_file(dir / "err");
  std::printf("figure: bad input: %zu bad lines among %lld good frames, peak RSS %.0f MiB\n",
              bad.size(), static_cast<long long>(good_frames), peak_mib(usage));
  EXPECT_EQ(query_int(db, kFrameRevisions), good_frames);
  EXPECT_EQ(query_int(db, "SELECT count(*) FROM dead_letters"),
            static_cast<std::int64_t>(bad.size()));
  EXPECT_EQ(query_int(db, "SELECT count(*) FROM dead_letters WHERE error = '' OR error IS NULL"),
            0);
  EXPECT_LT(peak_mib(usage), 1024) << "memory bounded by the line limit";
  EXPECT_EQ(integrity(db), "ok");
}

// A reader in a loop while the daemon writes: no error, and never half a frame. A frame's
// revision row, its observations (one per detection) and its source's last seq are written in
// one transaction (docs/schema.md), so a reader sees all of them or none.
TEST(Reliability, AReaderWhileTheDaemonWritesSeesNoErrorAndNoHalfFrame) {
  TempDir dir;
  const auto stream = long_stream(dir, kStreamFrames);
  const std::int64_t frames = static_cast<std::int64_t>(read_lines(stream).size()) - 1;
  const auto db = dir / "scene.db";
  const pid_t pid = start_daemon("--progress 0 " + quoted(db) + " --input " + quoted(stream),
                                 "/dev/null", dir / "err");
  // Before the daemon's first commit the file is missing or empty, and a reader is told so;
  // any other error (such as a half-created file taken for another program's) counts.
  const auto not_created_yet = [](const std::string& message) {
    return message.find("no such database") != std::string::npos ||
           message.find("empty, not a lost3dsg database") != std::string::npos;
  };
  std::int64_t reads = 0, errors = 0, half_frames = 0, cli_queries = 0;
  std::string first_error;
  for (int i = 0; i < 100000; ++i) {
    try {
      Store store = Store::open(db, OpenMode::kReadOnly);
      ReadTransaction snapshot(store.db());
      auto stmt = store.db().prepare(
          "SELECT (SELECT count(*) FROM revisions r WHERE r.kind = 'frame' AND "
          "r.n_detections <> "
          "(SELECT count(*) FROM observations o WHERE o.rev = r.rev)) + (SELECT "
          "count(*) FROM "
          "sources s WHERE s.last_seq IS NOT (SELECT max(seq) FROM revisions r WHERE r.source = "
          "s.source)), (SELECT count(*) FROM revisions WHERE kind = 'frame')");
      stmt.step();
      half_frames += stmt.column_int(0);
      SceneReader(store).live_nodes();
      ++reads;
      if (stmt.column_int(1) == frames) break;
    } catch (const std::exception& error) {
      if (not_created_yet(error.what())) continue;
      ++errors;
      if (first_error.empty()) first_error = error.what();
    }
    if (i % 25 == 0) {
      auto query = run_lost3dsg("query " + quoted(db) + " 'where is the mug' --json");
      ++cli_queries;
      if (query.status == 0 || not_created_yet(query.err)) continue;
      ++errors;
      if (first_error.empty()) first_error = query.err;
    }
  }
  kill(pid, SIGTERM);
  waitpid(pid, nullptr, 0);
  std::printf(
      "figure: reader/writer: %lld frames, %lld reads, %lld CLI queries, %lld errors, "
      "%lld half frames\n",
      static_cast<long long>(frames), static_cast<long long>(reads),
      static_cast<long long>(cli_queries), static_cast<long long>(errors),
      static_cast<long long>(half_frames));
  EXPECT_EQ(errors, 0) << first_error;
  EXPECT_EQ(half_frames, 0);
  EXPECT_GT(reads, 10);
}

}  // namespace
}  // namespace lost3dsg
