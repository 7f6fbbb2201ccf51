#include "ingest/ingest.h"

#include "ingest/line_splitter.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <vector>

namespace lost3dsg {

namespace {

using Clock = std::chrono::steady_clock;

// Redraws one line on a terminal at most every 100 ms; silent when disabled.
class Progress {
 public:
  Progress(bool enabled, std::int64_t total) : enabled_(enabled), total_(total) {}
  void update(const IngestSummary& summary, bool force = false) {
    if (!enabled_) return;
    auto now = Clock::now();
    if (!force && now - last_ < std::chrono::milliseconds(100)) return;
    last_ = now;
    double seconds = std::chrono::duration<double>(now - start_).count();
    double rate = seconds > 0 ? static_cast<double>(summary.lines) / seconds : 0;
    if (total_ > 0) {
      std::fprintf(stderr, "\ringest: %lld/%lld lines (%d%%), %.0f lines/s, %lld rejected ",
                   static_cast<long long>(summary.lines), static_cast<long long>(total_),
                   static_cast<int>(100 * summary.lines / total_), rate,
                   static_cast<long long>(summary.rejected));
    } else {
      std::fprintf(stderr, "\ringest: %lld lines, %.0f lines/s, %lld rejected ",
                   static_cast<long long>(summary.lines), rate,
                   static_cast<long long>(summary.rejected));
    }
  }
  void finish() {
    if (enabled_) std::fputc('\n', stderr);
  }

 private:
  bool enabled_;
  std::int64_t total_;
  Clock::time_point start_ = Clock::now();
  Clock::time_point last_{};
};

}  // namespace

std::int64_t count_lines(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<char> buffer(1 << 20);
  std::int64_t lines = 0;
  while (in.read(buffer.data(), static_cast<std::streamsize>(buffer.size())) || in.gcount() > 0) {
    for (std::streamsize i = 0; i < in.gcount(); ++i) lines += buffer[i] == '\n';
  }
  return lines;
}

StreamIngester::StreamIngester(Store& store, SceneUpdater& updater, IngestOptions options,
                               IngestCallbacks callbacks)
    : store_(store),
      updater_(updater),
      options_(std::move(options)),
      callbacks_(std::move(callbacks)) {}

void StreamIngester::consume(std::string_view text, std::size_t length, std::int64_t line_no) {
  if (!text.empty() && text.back() == '\r') text.remove_suffix(1);
  ++summary_.lines;
  if (text.find_first_not_of(" \t") == std::string_view::npos && length <= kMaxLineBytes) return;
  std::variant<InputLine, InputError> parsed =
      length > kMaxLineBytes
          ? std::variant<InputLine, InputError>(
                InputError{line_no, "", "",
                           "line of " + std::to_string(length) + " bytes, longer than " +
                               std::to_string(kMaxLineBytes) + " (the first " +
                               std::to_string(text.size()) + " are kept)"})
          : parse_line(text, {line_no, options_.base_dir, updater_.config().input,
                              updater_.config().perception});
  if (auto* error = std::get_if<InputError>(&parsed)) {
    reject(text, length, *error);
    return;
  }
  const InputLine& input = std::get<InputLine>(parsed);
  ApplyResult result;
  try {
    result = updater_.apply(input);
  } catch (const SqliteError& error) {
    if (!error.data_fault()) throw;  // the store's failure, not the line's: the ingest ends
    reject(text, length, {line_no, "", "", std::string("could not be applied: ") + error.what()});
    return;
  } catch (const std::logic_error& error) {  // a rule of ours the line broke: never stop here
    reject(text, length, {line_no, "", "", std::string("could not be applied: ") + error.what()});
    return;
  }
  if (callbacks_.on_mode_switch) {
    for (const ModeSwitch& change : result.switched) callbacks_.on_mode_switch(change, line_no);
  }
  switch (result.outcome) {
    case ApplyResult::Outcome::kApplied:
      ++summary_.applied;
      if (result.mode) ++summary_.frames_by_mode[result.source][static_cast<int>(*result.mode)];
      if (const auto* frame = std::get_if<Frame>(&input)) {
        summary_.newest_stamp =
            std::max(summary_.newest_stamp.value_or(frame->stamp), frame->stamp);
      }
      if (summary_.first_revision == 0) summary_.first_revision = result.revision;
      summary_.last_revision = result.revision;
      if (callbacks_.on_applied) callbacks_.on_applied(result);
      break;
    case ApplyResult::Outcome::kDuplicate:
      ++summary_.duplicates;
      break;
    case ApplyResult::Outcome::kUnchanged:
      ++summary_.unchanged;
      break;
  }
}

void StreamIngester::reject(std::string_view text, std::size_t length, const InputError& error) {
  ++summary_.rejected;
  store_.record_dead_letter({options_.input_name, error.line_no, text,
                             error.field.empty() ? std::nullopt : std::optional(error.field),
                             error.to_string(), length});
  if (callbacks_.on_reject) callbacks_.on_reject(error);
}

IngestSummary ingest_stream(std::istream& in, Store& store, SceneUpdater& updater,
                            const IngestOptions& options, const IngestCallbacks& callbacks) {
  const auto start = Clock::now();
  Progress progress(options.progress && isatty(STDERR_FILENO), options.total_lines);
  StreamIngester ingester(store, updater, options, callbacks);
  LineSplitter splitter(kMaxLineBytes);
  std::int64_t line_no = 0;
  const LineSplitter::OnLine on_line = [&](std::string_view text, std::size_t length) {
    ingester.consume(text, length, ++line_no);
    progress.update(ingester.summary());
  };
  std::vector<char> buffer(1 << 16);
  while (in.read(buffer.data(), static_cast<std::streamsize>(buffer.size())) || in.gcount() > 0) {
    splitter.feed({buffer.data(), static_cast<std::size_t>(in.gcount())}, on_line);
  }
  splitter.finish(on_line);
  IngestSummary summary = ingester.summary();
  progress.update(summary, true);
  progress.finish();
  summary.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return summary;
}

}  // namespace lost3dsg
