// engine/store/writer_lock.h: one writer per database at a time, across processes.
// Contract: while a WriterLock on a database lives, no other WriterLock on the same database
// exists in any process. It is released when destroyed and when its process dies, kill -9
// included (flock(2) on the lock file `<database>.lock`, which the kernel releases with the
// process; the file holds the holder's pid for messages and stays beside the database).
// Every writer holds one for its whole run: the scene update keeps the scene in memory, so a
// second writer's frames would be invisible to it (docs/ingest-format.md, "One writer at a time").
// Thread safety: a WriterLock belongs to one thread; one process takes one per database.
#pragma once

#include <sys/types.h>

#include <filesystem>
#include <functional>
#include <stdexcept>

namespace lost3dsg {

//! Another process holds the database's writer lock.
class WriterBusy : public std::runtime_error {
 public:
  WriterBusy(const std::string& what, pid_t holder) : std::runtime_error(what), holder_(holder) {}
  //! The holder's pid; 0 if the lock file did not name one.
  pid_t holder() const { return holder_; }

 private:
  pid_t holder_;
};

//! How long to wait for another writer to finish.
struct WriterWait {
  double seconds = 0;                         //!< 0: refuse at once
  std::function<void(pid_t holder)> on_wait;  //!< called once, when the wait begins; may be empty
};

class WriterLock {
 public:
  //! Takes the lock of `database`, waiting up to `wait.seconds` for its holder. Throws WriterBusy
  //! naming the holder's pid when it is still held then, std::runtime_error when the lock file
  //! cannot be created.
  static WriterLock acquire(const std::filesystem::path& database, const WriterWait& wait);

  WriterLock(WriterLock&& other) noexcept;
  WriterLock& operator=(WriterLock&& other) noexcept;
  WriterLock(const WriterLock&) = delete;
  WriterLock& operator=(const WriterLock&) = delete;
  ~WriterLock();

  //! The lock file of `database`.
  static std::filesystem::path path_for(const std::filesystem::path& database);

 private:
  explicit WriterLock(int fd) : fd_(fd) {}
  int fd_ = -1;
};

}  // namespace lost3dsg
