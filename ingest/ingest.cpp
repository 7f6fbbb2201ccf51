#include "ingest/ingest.h"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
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

IngestSummary ingest_stream(std::istream& in, Store& store, SceneUpdater& updater,
                            const IngestOptions& options, const IngestCallbacks& callbacks) {
  IngestSummary summary;
  const auto start = Clock::now();
  Progress progress(options.progress && isatty(STDERR_FILENO), options.total_lines);
  std::string line;
  for (std::int64_t line_no = 1; std::getline(in, line); ++line_no) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    ++summary.lines;
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    std::variant<InputLine, InputError> parsed =
        line.size() > kMaxLineBytes
            ? std::variant<InputLine, InputError>(InputError{
                  line_no, "", "", "line longer than " + std::to_string(kMaxLineBytes) + " bytes"})
            : parse_line(line, {line_no, options.base_dir});
    if (auto* error = std::get_if<InputError>(&parsed)) {
      ++summary.rejected;
      store.record_dead_letter(
          {options.input_name, error->line_no, std::string_view(line).substr(0, kMaxLineBytes),
           error->field.empty() ? std::nullopt : std::optional(error->field), error->to_string()});
      if (callbacks.on_reject) callbacks.on_reject(*error);
    } else {
      ApplyResult result = updater.apply(std::get<InputLine>(parsed));
      if (callbacks.on_mode_switch) {
        for (const ModeSwitch& change : result.switched) callbacks.on_mode_switch(change, line_no);
      }
      switch (result.outcome) {
        case ApplyResult::Outcome::kApplied:
          ++summary.applied;
          if (result.mode) ++summary.frames_by_mode[result.source][static_cast<int>(*result.mode)];
          if (summary.first_revision == 0) summary.first_revision = result.revision;
          summary.last_revision = result.revision;
          if (callbacks.on_applied) callbacks.on_applied(result);
          break;
        case ApplyResult::Outcome::kDuplicate:
          ++summary.duplicates;
          break;
        case ApplyResult::Outcome::kUnchanged:
          ++summary.unchanged;
          break;
      }
    }
    progress.update(summary);
  }
  progress.update(summary, true);
  progress.finish();
  summary.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return summary;
}

}  // namespace lost3dsg
