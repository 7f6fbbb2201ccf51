// ingest/line_splitter.h: bytes as they arrive (a read() of a file, a pipe or a socket) -> whole
// lines. Contract: memory stays bounded by the longest line allowed: a longer line is not kept,
// only its first kKeptOfLongLine bytes and its length, so that it can be rejected and recorded.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <string_view>

namespace lost3dsg {

class LineSplitter {
 public:
  //! `text`: the line without its '\n' (a trailing '\r' is the reader's to strip). `length`: the
  //! line's full length; above the limit, `text` is only its first kKeptOfLongLine bytes.
  using OnLine = std::function<void(std::string_view text, std::size_t length)>;
  static constexpr std::size_t kKeptOfLongLine = 4096;

  explicit LineSplitter(std::size_t max_line_bytes) : max_line_bytes_(max_line_bytes) {}

  //! Calls `on_line` for every line that `bytes` completes.
  void feed(std::string_view bytes, const OnLine& on_line);
  //! At the end of the input: calls `on_line` for a last line without '\n', if any.
  void finish(const OnLine& on_line);
  //! Bytes of the lines delivered so far, newlines included: where the next line starts.
  std::size_t consumed() const { return consumed_; }

 private:
  void deliver(const OnLine& on_line, std::size_t terminator);
  std::size_t max_line_bytes_;
  std::string partial_;     // the current line so far (its first bytes only, when too long)
  std::size_t length_ = 0;  // the current line's length so far
  std::size_t consumed_ = 0;
};

}  // namespace lost3dsg
