#include "engine/store/writer_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <utility>

namespace lost3dsg {

namespace {

pid_t read_holder(int fd) {
  char text[32] = {};
  const ssize_t n = pread(fd, text, sizeof text - 1, 0);
  return n > 0 ? static_cast<pid_t>(std::strtol(text, nullptr, 10)) : 0;
}

//! The holder's pid for a refusal message. A writer locks first and writes its pid just after,
//! so an empty file is given a moment (up to 0.2 s) before the message names no one.
pid_t read_settled_holder(int fd) {
  pid_t holder = read_holder(fd);
  for (int attempt = 0; holder == 0 && attempt < 20; ++attempt) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    holder = read_holder(fd);
  }
  return holder;
}

void write_holder(int fd) {
  const std::string text = std::to_string(getpid()) + "\n";
  // Written over the last holder's pid, then cut to length, so a reader never finds the file
  // empty once a pid is in it. The pid is for messages only: a failed write leaves the lock
  // held and correct.
  if (pwrite(fd, text.data(), text.size(), 0) == static_cast<ssize_t>(text.size())) {
    [[maybe_unused]] const int cut = ftruncate(fd, static_cast<off_t>(text.size()));
  }
}

std::string seconds_text(double seconds) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", seconds);
  return text;
}

}  // namespace

std::filesystem::path WriterLock::path_for(const std::filesystem::path& database) {
  return database.string() + ".lock";
}

WriterLock WriterLock::acquire(const std::filesystem::path& database, const WriterWait& wait) {
  const std::filesystem::path path = path_for(database);
  const int fd = open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) {
    const bool read_only = errno == EACCES || errno == EROFS;
    throw std::runtime_error(path.string() + ": cannot create the writer lock file: " +
                             (read_only ? "the folder is read-only for this user; a writer "
                                          "creates files beside the database ("
                                        : "(") +
                             std::strerror(errno) + ")");
  }
  WriterLock lock(fd);
  using Clock = std::chrono::steady_clock;
  const auto deadline = Clock::now() + std::chrono::duration<double>(wait.seconds);
  bool waiting = false;
  while (flock(fd, LOCK_EX | LOCK_NB) != 0) {
    if (errno == EINTR) continue;
    if (errno != EWOULDBLOCK) {
      throw std::runtime_error(path.string() + ": cannot lock: " + std::strerror(errno));
    }
    if (Clock::now() >= deadline) {
      const pid_t holder = read_settled_holder(fd);
      const std::string who =
          holder ? "the writer pid " + std::to_string(holder) : "another writer";
      throw WriterBusy(
          database.string() + ": " + who + " holds it (lock file " + path.string() +
              "); one writer at a time" +
              (wait.seconds > 0 ? ", waited " + seconds_text(wait.seconds) + " s" : std::string()),
          holder);
    }
    if (!waiting && wait.on_wait) wait.on_wait(read_holder(fd));
    waiting = true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  write_holder(fd);
  return lock;
}

WriterLock::WriterLock(WriterLock&& other) noexcept : fd_(std::exchange(other.fd_, -1)) {}

WriterLock& WriterLock::operator=(WriterLock&& other) noexcept {
  std::swap(fd_, other.fd_);
  return *this;
}

WriterLock::~WriterLock() {
  if (fd_ >= 0) close(fd_);  // releases the flock
}

}  // namespace lost3dsg
