#include "ingest/line_splitter.h"

namespace lost3dsg {

void LineSplitter::feed(std::string_view bytes, const OnLine& on_line) {
  while (!bytes.empty()) {
    const std::size_t newline = bytes.find('\n');
    const std::string_view piece = bytes.substr(0, newline);
    length_ += piece.size();
    if (length_ <= max_line_bytes_) {
      partial_.append(piece);
    } else if (partial_.size() > kKeptOfLongLine) {
      partial_.resize(kKeptOfLongLine);  // too long: no longer kept
      partial_.shrink_to_fit();
    } else if (partial_.size() < kKeptOfLongLine) {
      partial_.append(piece.substr(0, kKeptOfLongLine - partial_.size()));
    }
    if (newline == std::string_view::npos) return;
    deliver(on_line, 1);
    bytes.remove_prefix(newline + 1);
  }
}

void LineSplitter::finish(const OnLine& on_line) {
  if (length_ > 0) deliver(on_line, 0);
}

void LineSplitter::deliver(const OnLine& on_line, std::size_t terminator) {
  const std::size_t length = length_;
  consumed_ += length + terminator;
  std::string text = std::move(partial_);
  partial_.clear();
  length_ = 0;
  on_line(text, length);
}

}  // namespace lost3dsg
