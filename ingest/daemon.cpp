#include "ingest/daemon.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/signalfd.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <vector>

#include "engine/store/compaction.h"
#include "ingest/line_splitter.h"

namespace lost3dsg {

namespace {

using Clock = std::chrono::steady_clock;
constexpr std::size_t kReadBytes = 1 << 16;

[[noreturn]] void fail(const std::string& what) {
  throw std::runtime_error(what + ": " + std::strerror(errno));
}

// A whole line as LineSplitter hands it out; with its number, as an Input hands it out.
using Deliver = LineSplitter::OnLine;
using OnNumberedLine =
    std::function<void(std::string_view text, std::size_t length, std::int64_t line_no)>;

// Owns a file descriptor.
class Fd {
 public:
  explicit Fd(int fd = -1) : fd_(fd) {}
  Fd(Fd&& other) noexcept : fd_(std::exchange(other.fd_, -1)) {}
  Fd& operator=(Fd&& other) noexcept {
    std::swap(fd_, other.fd_);
    return *this;
  }
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  int get() const { return fd_; }
  explicit operator bool() const { return fd_ >= 0; }

 private:
  int fd_;
};

// SIGTERM, SIGINT and SIGUSR1, blocked while the daemon runs and read between two reads of input:
// a frame being applied is always finished.
class Signals {
 public:
  Signals() : set_(daemon_signals()) {
    if (pthread_sigmask(SIG_BLOCK, &set_, &previous_) != 0) fail("sigprocmask");
    fd_ = Fd(signalfd(-1, &set_, SFD_NONBLOCK | SFD_CLOEXEC));  // pending ones included
    if (!fd_) fail("signalfd");
  }
  static sigset_t daemon_signals() {
    sigset_t set;
    sigemptyset(&set);
    for (int signal : {SIGTERM, SIGINT, SIGUSR1}) sigaddset(&set, signal);
    return set;
  }
  Signals(const Signals&) = delete;
  Signals& operator=(const Signals&) = delete;
  ~Signals() { pthread_sigmask(SIG_SETMASK, &previous_, nullptr); }
  int fd() const { return fd_.get(); }
  //! Reads the signals that arrived: stop (SIGTERM, SIGINT) and report (SIGUSR1) become true.
  void take(bool& stop, bool& report) const {
    signalfd_siginfo info;
    while (::read(fd_.get(), &info, sizeof info) == static_cast<ssize_t>(sizeof info)) {
      if (info.ssi_signo == SIGUSR1) {
        report = true;
      } else {
        stop = true;
      }
    }
  }

 private:
  sigset_t set_, previous_;
  Fd fd_;
};

enum class ReadResult { kMore, kIdle, kEnded };

// Where lines come from. read() reads at most one chunk per descriptor, never blocking.
class Input {
 public:
  virtual ~Input() = default;
  //! Descriptors whose readiness should wake the loop (a followed file has none: it is polled).
  virtual std::vector<int> fds() const = 0;
  virtual ReadResult read(const OnNumberedLine& on_line) = 0;
};

// Reads one chunk of `fd` into `splitter`; -1: nothing to read now, 0: its end. A read error
// ends the daemon, unless `error_ends_input` (a writer's connection): then it is that input's end.
ssize_t read_chunk(int fd, LineSplitter& splitter, const Deliver& deliver,
                   bool error_ends_input = false) {
  static thread_local std::vector<char> buffer(kReadBytes);
  const ssize_t n = ::read(fd, buffer.data(), buffer.size());
  if (n > 0) splitter.feed({buffer.data(), static_cast<std::size_t>(n)}, deliver);
  if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
    if (error_ends_input) return 0;
    fail("read");
  }
  return n;
}

// A file that grows, as `tail -F` follows it: appends, a rename and a new file at the path
// (rotation), a truncation (copytruncate). Each line's end is stored as the resume position.
class FollowedFile : public Input {
 public:
  FollowedFile(Store& store, std::string path, std::function<void(const std::string&)> log)
      : store_(store), path_(std::move(path)), log_(std::move(log)) {
    if (!open(true)) log_(path_ + ": does not exist yet; waiting for it");
  }
  std::vector<int> fds() const override { return {}; }

  ReadResult read(const OnNumberedLine& on_line) override {
    if (!fd_ && !open(false)) return ReadResult::kIdle;
    const Deliver deliver = [&](std::string_view text, std::size_t length) {
      on_line(text, length, ++line_no_);
      store_.save_input_position({path_, device_, inode_,
                                  start_ + static_cast<std::int64_t>(splitter_.consumed()),
                                  line_no_});
    };
    const ssize_t n = read_chunk(fd_.get(), splitter_, deliver);
    if (n > 0) {
      read_ += n;
      return ReadResult::kMore;
    }
    struct stat now;
    if (fstat(fd_.get(), &now) == 0 && now.st_size < read_) {
      log_(path_ + ": truncated; reading it from its start");
      restart_at(0, 0);
      return ReadResult::kMore;
    }
    struct stat at_path;
    if (::stat(path_.c_str(), &at_path) != 0 ||
        static_cast<std::int64_t>(at_path.st_ino) != inode_ ||
        static_cast<std::int64_t>(at_path.st_dev) != device_) {
      splitter_.finish(deliver);  // the rotated file's last line, though it has no newline
      fd_ = Fd();
      log_(path_ + ": rotated; reading the new file");
      return open(false) ? ReadResult::kMore : ReadResult::kIdle;
    }
    return ReadResult::kIdle;
  }

 private:
  // Opens the file at the path; the first time, where the last run stopped if it is that file.
  bool open(bool resume) {
    fd_ = Fd(::open(path_.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK));
    if (!fd_) {
      if (errno != ENOENT) fail(path_);
      return false;
    }
    struct stat st;
    if (fstat(fd_.get(), &st) != 0) fail(path_);
    device_ = static_cast<std::int64_t>(st.st_dev);
    inode_ = static_cast<std::int64_t>(st.st_ino);
    const std::optional<InputPosition> saved = store_.input_position(path_);
    if (resume && saved && saved->device == device_ && saved->inode == inode_ &&
        saved->offset <= st.st_size) {
      restart_at(saved->offset, saved->line_no);
      log_(path_ + ": resuming after line " + std::to_string(saved->line_no));
    } else {
      restart_at(0, 0);
    }
    return true;
  }
  void restart_at(std::int64_t offset, std::int64_t line_no) {
    if (lseek(fd_.get(), offset, SEEK_SET) < 0) fail(path_);
    start_ = read_ = offset;
    line_no_ = line_no;
    splitter_ = LineSplitter(kMaxLineBytes);
  }

  Store& store_;
  std::string path_;
  std::function<void(const std::string&)> log_;
  Fd fd_;
  std::int64_t device_ = 0, inode_ = 0;
  std::int64_t start_ = 0;  // offset the splitter started at
  std::int64_t read_ = 0;   // offset read up to
  std::int64_t line_no_ = 0;
  LineSplitter splitter_{kMaxLineBytes};
};

// Standard input (its end ends the daemon) or a named pipe (opened for writing too, so that
// writers may come and go without an end).
class Stream : public Input {
 public:
  explicit Stream(const std::string& input) {
    if (input == "-") {
      fd_ = Fd(dup(STDIN_FILENO));
      if (!fd_) fail("standard input");
      ends_ = true;
    } else {
      fd_ = Fd(::open(input.c_str(), O_RDWR | O_CLOEXEC));
      if (!fd_) fail(input);
    }
    const int flags = fcntl(fd_.get(), F_GETFL);
    if (flags < 0 || fcntl(fd_.get(), F_SETFL, flags | O_NONBLOCK) < 0) fail(input);
  }
  std::vector<int> fds() const override { return {fd_.get()}; }
  ReadResult read(const OnNumberedLine& on_line) override {
    const Deliver deliver = [&](std::string_view text, std::size_t length) {
      on_line(text, length, ++line_no_);
    };
    const ssize_t n = read_chunk(fd_.get(), splitter_, deliver);
    if (n > 0) return ReadResult::kMore;
    if (n == 0 && ends_) {
      splitter_.finish(deliver);
      return ReadResult::kEnded;
    }
    return ReadResult::kIdle;
  }

 private:
  Fd fd_;
  bool ends_ = false;
  std::int64_t line_no_ = 0;
  LineSplitter splitter_{kMaxLineBytes};
};

// A Unix domain socket: each connection is a stream of lines; lines are numbered in arrival order
// over all connections. A connection's last line without a newline is a line.
class Listener : public Input {
 public:
  explicit Listener(std::filesystem::path path) : path_(std::move(path)) {
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    if (path_.string().size() >= sizeof address.sun_path) {
      throw std::runtime_error(path_.string() + ": socket path too long");
    }
    std::strcpy(address.sun_path, path_.c_str());
    const auto* generic = reinterpret_cast<const sockaddr*>(&address);
    struct stat st;
    if (lstat(path_.c_str(), &st) == 0) {
      if (!S_ISSOCK(st.st_mode)) {
        throw std::runtime_error(path_.string() + ": exists and is not a socket; refusing it");
      }
      Fd probe(socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0));
      if (connect(probe.get(), generic, sizeof address) == 0) {
        throw std::runtime_error(path_.string() + ": another process listens on it");
      }
      ::unlink(path_.c_str());  // left by a daemon that died
    }
    fd_ = Fd(socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0));
    if (!fd_) fail("socket");
    if (bind(fd_.get(), generic, sizeof address) != 0) fail(path_.string());
    bound_ = true;
    if (chmod(path_.c_str(), 0660) != 0) fail(path_.string());
    if (listen(fd_.get(), 64) != 0) fail(path_.string());
  }
  Listener(const Listener&) = delete;
  Listener& operator=(const Listener&) = delete;
  ~Listener() override {
    if (bound_) ::unlink(path_.c_str());
  }
  std::vector<int> fds() const override {
    std::vector<int> fds{fd_.get()};
    for (const auto& client : clients_) fds.push_back(client->fd.get());
    return fds;
  }
  ReadResult read(const OnNumberedLine& on_line) override {
    for (int fd; (fd = accept4(fd_.get(), nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC)) >= 0;) {
      clients_.push_back(std::make_unique<Client>(Fd(fd)));
    }
    const Deliver deliver = [&](std::string_view text, std::size_t length) {
      on_line(text, length, ++line_no_);
    };
    ReadResult result = ReadResult::kIdle;
    for (auto it = clients_.begin(); it != clients_.end();) {
      // A connection reset by its writer ends that connection, never the daemon.
      const ssize_t n = read_chunk((*it)->fd.get(), (*it)->splitter, deliver, true);
      if (n > 0) result = ReadResult::kMore;
      if (n == 0) {
        (*it)->splitter.finish(deliver);
        it = clients_.erase(it);
      } else {
        ++it;
      }
    }
    return result;
  }

 private:
  struct Client {
    explicit Client(Fd f) : fd(std::move(f)) {}
    Fd fd;
    LineSplitter splitter{kMaxLineBytes};
  };
  std::filesystem::path path_;
  Fd fd_;
  bool bound_ = false;
  std::vector<std::unique_ptr<Client>> clients_;
  std::int64_t line_no_ = 0;
};

std::unique_ptr<Input> open_input(Store& store, const DaemonOptions& options,
                                  const std::function<void(const std::string&)>& log) {
  if (!options.listen.empty()) return std::make_unique<Listener>(options.listen);
  struct stat st;
  if (options.input == "-" || (::stat(options.input.c_str(), &st) == 0 && S_ISFIFO(st.st_mode))) {
    return std::make_unique<Stream>(options.input);
  }
  return std::make_unique<FollowedFile>(store, options.input, log);
}

// "1520 applied, 3 rejected, 12 duplicates, 0 unchanged; lag 0.31 s; 28.4 frames/s"
std::string progress_line(const IngestSummary& summary, std::int64_t applied_before,
                          double seconds) {
  char lag[32] = "no frame yet";
  if (summary.newest_stamp) {
    const double now =
        std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
    std::snprintf(lag, sizeof lag, "%.2f s", now - *summary.newest_stamp);
  }
  char line[256];
  std::snprintf(line, sizeof line,
                "%lld applied, %lld rejected, %lld duplicates, %lld unchanged; lag %s; "
                "%.1f frames/s",
                static_cast<long long>(summary.applied), static_cast<long long>(summary.rejected),
                static_cast<long long>(summary.duplicates),
                static_cast<long long>(summary.unchanged), lag,
                seconds > 0 ? static_cast<double>(summary.applied - applied_before) / seconds : 0);
  return line;
}

}  // namespace

void hold_daemon_signals() {
  const sigset_t set = Signals::daemon_signals();
  if (pthread_sigmask(SIG_BLOCK, &set, nullptr) != 0) fail("sigprocmask");
}

IngestSummary run_daemon(Store& store, SceneUpdater& updater, const DaemonOptions& options,
                         const DaemonCallbacks& callbacks) {
  const auto log = [&](const std::string& line) {
    if (callbacks.log) callbacks.log(line);
  };
  const Signals signals;
  std::unique_ptr<Input> input = open_input(store, options, log);
  const std::string name =
      options.listen.empty() ? options.input : "unix:" + options.listen.string();
  StreamIngester ingester(store, updater, {name, options.base_dir, false, 0}, callbacks.ingest);
  const OnNumberedLine on_line = [&](std::string_view text, std::size_t length,
                                     std::int64_t line_no) {
    ingester.consume(text, length, line_no);
  };

  const auto start = Clock::now();
  auto last_report = start;
  std::int64_t applied_at_last_report = 0;
  const auto report = [&] {
    const auto now = Clock::now();
    log(progress_line(ingester.summary(), applied_at_last_report,
                      std::chrono::duration<double>(now - last_report).count()));
    last_report = now;
    applied_at_last_report = ingester.summary().applied;
  };
  auto last_compaction = start;
  const auto compact = [&] {
    if (!options.keep_observations) return;
    const Compaction done = compact_observations(store, *options.keep_observations);
    last_compaction = Clock::now();
    if (done.observations > 0 || done.cached_texts > 0)
      log("compact: " + std::to_string(done.observations) + " observations through revision " +
          std::to_string(done.through_revision.value_or(0)) + " stripped of their texts, " +
          std::to_string(done.cached_texts) + " texts dropped from the embedding cache");
  };
  compact();
  bool stop = false, more = true;
  while (!stop) {
    std::vector<pollfd> fds{{signals.fd(), POLLIN, 0}};
    for (int fd : input->fds()) fds.push_back({fd, POLLIN, 0});
    const int timeout_ms = more ? 0 : static_cast<int>(std::lround(options.poll_interval * 1000));
    if (poll(fds.data(), fds.size(), timeout_ms) < 0 && errno != EINTR) fail("poll");
    bool report_now = false;
    signals.take(stop, report_now);
    if (stop) break;
    const ReadResult result = input->read(on_line);
    more = result == ReadResult::kMore;
    if (report_now ||
        (options.progress_interval > 0 &&
         Clock::now() - last_report >= std::chrono::duration<double>(options.progress_interval))) {
      report();
    }
    if (options.keep_observations &&
        Clock::now() - last_compaction >= std::chrono::duration<double>(options.compact_interval))
      compact();
    if (result == ReadResult::kEnded) break;
  }
  compact();
  report();
  IngestSummary summary = ingester.summary();
  summary.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return summary;
}

}  // namespace lost3dsg
