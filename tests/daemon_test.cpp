// End-to-end tests of `lost3dsg daemon` (docs/running-on-a-robot.md): its four inputs, SIGTERM,
// SIGUSR1, the writer lock, rotation, and a restart that applies nothing twice and skips nothing.
#include <fcntl.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <functional>
#include <sstream>
#include <thread>

#include "engine/store/store.h"
#include "tests/support/end_to_end.h"
#include "tests/support/test_support.h"

namespace lost3dsg {
namespace {

using testing::eventually;
using testing::export_text;
using ::testing::HasSubstr;
using testing::kDistinctFrames;
using testing::kFrameRevisions;
using testing::query_int;
using testing::quoted;
using testing::read_lines;
using testing::run_lost3dsg;
using testing::TempDir;

// `lost3dsg daemon ARGS` in the background, its standard error in a file.
class Daemon {
 public:
  Daemon(const std::string& args, std::filesystem::path err)
      : err_(std::move(err)), pid_(testing::start_lost3dsg("daemon " + args, "/dev/null", err_)) {}
  Daemon(const Daemon&) = delete;
  Daemon& operator=(const Daemon&) = delete;
  ~Daemon() {
    if (pid_ > 0) stop(SIGKILL);
  }
  pid_t pid() const { return pid_; }
  std::string err() const { return testing::read_file(err_); }
  void signal(int number) const { kill(pid_, number); }
  //! Sends `number` and returns the exit status (-1: ended by a signal).
  int stop(int number = SIGTERM) {
    kill(pid_, number);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

 private:
  std::filesystem::path err_;
  pid_t pid_ = -1;
};

const std::string kDeadLetters = "SELECT count(*) FROM dead_letters";

std::int64_t frames_in(const std::vector<std::string>& lines) {
  std::int64_t frames = 0;
  for (const std::string& line : lines) frames += line.find("\"frame\"") != std::string::npos;
  return frames;
}

std::string join(std::vector<std::string>::const_iterator begin,
                 std::vector<std::string>::const_iterator end) {
  std::string text;
  for (auto it = begin; it != end; ++it) text += *it + "\n";
  return text;
}

void append(const std::filesystem::path& file, const std::string& text) {
  std::ofstream(file, std::ios::app | std::ios::binary) << text;
}

// A simulated stream and the export of an uninterrupted ingest of it.
struct Stream {
  TempDir dir;
  std::vector<std::string> lines;
  std::string uninterrupted;
  Stream() {
    EXPECT_EQ(run_lost3dsg("sim --level 1 --seed 3 --out " + quoted(dir.path())).status, 0);
    lines = read_lines(dir / "frames.jsonl");
    EXPECT_EQ(
        run_lost3dsg("ingest -q " + quoted(dir / "whole.db") + " " + quoted(dir / "frames.jsonl"))
            .status,
        0);
    uninterrupted = export_text(dir / "whole.db");
  }
  auto at(std::size_t fraction_of_8) const {
    return lines.begin() + static_cast<long>(lines.size() * fraction_of_8 / 8);
  }
};

TEST(Daemon, FollowsAFileThroughAppendsAndRotationAndResumesWhereItStopped) {
  Stream s;
  const auto db = s.dir / "scene.db", log = s.dir / "robot.jsonl";
  testing::write_file(log, join(s.lines.begin(), s.at(2)));
  {
    Daemon daemon("--progress 0 " + quoted(db) + " --input " + quoted(log), s.dir / "err1");
    const auto first = frames_in(std::vector<std::string>(s.lines.cbegin(), s.at(2)));
    ASSERT_TRUE(eventually([&] { return query_int(db, kFrameRevisions) == first; }))
        << daemon.err();
    append(log, join(s.at(2), s.at(4)) + "{\"type\": \"frame\", \"seq\": \n");
    ASSERT_TRUE(eventually([&] { return query_int(db, kDeadLetters) == 1; })) << daemon.err();
    // Rotation: the file is renamed and a new one takes its path.
    std::filesystem::rename(log, s.dir / "robot.jsonl.1");
    testing::write_file(log, join(s.at(4), s.at(6)));
    const auto before_stop = frames_in(std::vector<std::string>(s.lines.cbegin(), s.at(6)));
    ASSERT_TRUE(eventually([&] { return query_int(db, kFrameRevisions) == before_stop; }))
        << daemon.err();
    EXPECT_EQ(daemon.stop(SIGTERM), 0) << daemon.err();
    EXPECT_THAT(daemon.err(), HasSubstr("robot.jsonl: rotated; reading the new file"));
  }
  // Stopped, then restarted on the same file while it grew.
  append(log, join(s.at(6), s.lines.end()));
  Daemon daemon("--progress 0 " + quoted(db) + " --input " + quoted(log), s.dir / "err2");
  ASSERT_TRUE(eventually([&] { return query_int(db, kFrameRevisions) == frames_in(s.lines); }))
      << daemon.err();
  EXPECT_EQ(daemon.stop(SIGINT), 0);
  EXPECT_THAT(daemon.err(), HasSubstr("resuming after line"));
  EXPECT_THAT(daemon.err(), HasSubstr("0 duplicates")) << "the restart read on, not again";
  EXPECT_EQ(query_int(db, kDistinctFrames), frames_in(s.lines));
  EXPECT_EQ(query_int(db, kDeadLetters), 1) << "a rejected line is recorded once";
  EXPECT_EQ(query_int(db, "SELECT count(*) FROM dead_letters WHERE line_no = " +
                              std::to_string(s.at(4) - s.lines.begin() + 1)),
            1);
  EXPECT_EQ(export_text(db), s.uninterrupted);
}

TEST(Daemon, ASecondDaemonOnTheDatabaseIsRefusedNamingTheFirst) {
  Stream s;
  const auto db = s.dir / "scene.db";
  Daemon daemon(quoted(db) + " --input " + quoted(s.dir / "frames.jsonl"), s.dir / "err");
  ASSERT_TRUE(eventually([&] { return query_int(db, kFrameRevisions) == frames_in(s.lines); }));
  auto second = run_lost3dsg("daemon " + quoted(db) + " --input " + quoted(s.dir / "frames.jsonl"));
  EXPECT_EQ(second.status, 1);
  EXPECT_THAT(second.err,
              HasSubstr("the writer pid " + std::to_string(daemon.pid()) + " holds it"));
  EXPECT_EQ(daemon.stop(), 0);
}

TEST(Daemon, ASigtermWhileItStartsEndsItCleanly) {
  TempDir dir;
  Daemon daemon(quoted(dir / "scene.db") + " --input " + quoted(dir / "later.jsonl"), dir / "err");
  // The database exists: the daemon is past its options and opening the store or loading models.
  ASSERT_TRUE(eventually([&] { return std::filesystem::exists(dir / "scene.db"); }));
  EXPECT_EQ(daemon.stop(SIGTERM), 0) << daemon.err();
}

TEST(Daemon, ReportsProgressOnSigusr1AndEndsWithStandardInput) {
  Stream s;
  const auto db = s.dir / "scene.db";
  {
    Daemon daemon("--progress 0 " + quoted(db) + " --input " + quoted(s.dir / "frames.jsonl"),
                  s.dir / "err");
    ASSERT_TRUE(eventually([&] { return query_int(db, kFrameRevisions) == frames_in(s.lines); }));
    daemon.signal(SIGUSR1);
    ASSERT_TRUE(eventually([&] { return daemon.err().find("frames/s") != std::string::npos; }));
    EXPECT_THAT(daemon.err(),
                HasSubstr(std::to_string(query_int(db, "SELECT count(*) FROM revisions")) +
                          " applied, 0 rejected"));
    EXPECT_THAT(daemon.err(), HasSubstr("; lag "));
    EXPECT_EQ(daemon.stop(), 0);
  }
  const auto piped = s.dir / "piped.db";
  auto result =
      run_lost3dsg("daemon " + quoted(piped) + " --input - < " + quoted(s.dir / "frames.jsonl"));
  EXPECT_EQ(result.status, 0) << result.err;
  EXPECT_EQ(export_text(piped), s.uninterrupted);
}

// #19: a daemon runs for months holding the writer lock, so it compacts by itself: the old
// observations lose their texts (here at its end), and the scene is the same as without.
TEST(Daemon, CompactsOldObservationsItselfAndTheSceneStaysTheSame) {
  Stream s;
  const auto db = s.dir / "scene.db";
  const auto result = run_lost3dsg("daemon " + quoted(db) + " --input - --keep-observations 5s < " +
                                   quoted(s.dir / "frames.jsonl"));
  ASSERT_EQ(result.status, 0) << result.err;
  EXPECT_THAT(result.err, HasSubstr("stripped of their texts"));
  EXPECT_GT(query_int(db,
                      "SELECT count(*) FROM observations WHERE description IS NULL AND "
                      "decision <> 'pending'"),
            0);
  EXPECT_EQ(query_int(db,
                      "SELECT count(*) FROM observations o JOIN revisions r ON r.rev = o.rev "
                      "WHERE o.description IS NULL AND r.stamp >= (SELECT max(stamp) - 5 "
                      "FROM revisions)"),
            0)
      << "the last 5 s are kept whole";
  EXPECT_EQ(export_text(db), s.uninterrupted);
  const auto typo = run_lost3dsg("daemon " + quoted(s.dir / "other.db") +
                                 " --input - --keep-observations 5 < /dev/null");
  EXPECT_EQ(typo.status, 1);
  EXPECT_THAT(typo.err, HasSubstr("--keep-observations: '5' is no duration"));
}

TEST(Daemon, ReadsANamedPipeWhoseWritersComeAndGo) {
  Stream s;
  const auto db = s.dir / "scene.db", fifo = s.dir / "frames.fifo";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  Daemon daemon(quoted(db) + " --input " + quoted(fifo), s.dir / "err");
  append(fifo, join(s.lines.begin(), s.at(4)));  // one writer opens, writes and closes
  append(fifo, join(s.at(4), s.lines.end()));    // then another
  ASSERT_TRUE(eventually([&] { return query_int(db, kFrameRevisions) == frames_in(s.lines); }))
      << daemon.err();
  EXPECT_EQ(daemon.stop(), 0);
  EXPECT_EQ(export_text(db), s.uninterrupted);
}

//! Connects to a Unix socket; -1 if it cannot.
int connect_to(const std::filesystem::path& path) {
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  std::strncpy(address.sun_path, path.c_str(), sizeof address.sun_path - 1);
  const int fd = socket(AF_UNIX, SOCK_STREAM, 0);
  if (connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) {
    close(fd);
    return -1;
  }
  return fd;
}

void send_all(int fd, const std::string& text) {
  for (std::size_t sent = 0; sent < text.size();) {
    const ssize_t n = ::send(fd, text.data() + sent, text.size() - sent, MSG_NOSIGNAL);
    ASSERT_GT(n, 0);
    sent += static_cast<std::size_t>(n);
  }
}

TEST(Daemon, ListensOnAUnixSocketForSeveralWritersAndRemovesItOnExit) {
  Stream s;
  const auto db = s.dir / "scene.db", socket_path = s.dir / "lost3dsg.sock";
  Daemon daemon(quoted(db) + " --listen unix:" + quoted(socket_path), s.dir / "err");
  int robot = -1;
  ASSERT_TRUE(eventually([&] { return (robot = connect_to(socket_path)) >= 0; })) << daemon.err();
  struct stat st;
  ASSERT_EQ(stat(socket_path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0660u);
  // A second writer, another source, with a bad line and a last line without its newline.
  const int other = connect_to(socket_path);
  ASSERT_GE(other, 0);
  send_all(robot, join(s.lines.begin(), s.at(4)));
  send_all(other,
           "not json\n{\"type\": \"frame\", \"seq\": 1, \"stamp\": 1765650000, \"source\": "
           "\"arm\", \"detections\": []}");
  close(other);
  send_all(robot, join(s.at(4), s.lines.end()));
  close(robot);
  ASSERT_TRUE(eventually([&] { return query_int(db, kFrameRevisions) == frames_in(s.lines) + 1; }))
      << daemon.err();
  EXPECT_EQ(query_int(db, kDeadLetters), 1);
  EXPECT_EQ(query_int(db, "SELECT count(*) FROM dead_letters WHERE input = 'unix:" +
                              socket_path.string() + "'"),
            1);
  EXPECT_EQ(daemon.stop(SIGTERM), 0) << daemon.err();
  EXPECT_FALSE(std::filesystem::exists(socket_path));
}

TEST(Daemon, RefusesAListenPathThatIsNotASocket) {
  TempDir dir;
  testing::write_file(dir / "taken", "mine");
  auto result = run_lost3dsg("daemon " + quoted(dir / "scene.db") +
                             " --listen unix:" + quoted(dir / "taken"));
  EXPECT_EQ(result.status, 1);
  EXPECT_THAT(result.err, HasSubstr("exists and is not a socket"));
  EXPECT_EQ(testing::read_file(dir / "taken"), "mine");
  EXPECT_EQ(run_lost3dsg("daemon " + quoted(dir / "scene.db")).status, 2);
  EXPECT_EQ(run_lost3dsg("daemon " + quoted(dir / "scene.db") + " --listen tcp:1").status, 2);
}

}  // namespace
}  // namespace lost3dsg
