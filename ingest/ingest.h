// ingest/ingest.h: a JSON Lines stream (docs/ingest-format.md) -> the store, line by line.
// Contract: each valid line is applied (one revision when it changes the scene); each invalid line,
// and each line that cannot be applied (a map naming two rooms alike breaks the schema's unique
// names), is reported, recorded in dead_letters with its error, and changes no scene data; the
// rest of the stream is still applied. Errors of the store itself (disk full, I/O) end the ingest
// by throwing: they are not the input's fault.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <istream>
#include <map>
#include <optional>
#include <string>

#include "engine/store/store.h"
#include "engine/tracking/scene_update.h"
#include "ingest/frame_parser.h"

namespace lost3dsg {

struct IngestOptions {
  std::string input_name = "-";    //!< for dead letters and messages
  std::filesystem::path base_dir;  //!< depth image paths are relative to it
  bool progress = false;           //!< redraw a progress line on standard error
  std::int64_t total_lines = 0;    //!< for the progress line; 0 if unknown
};

struct IngestSummary {
  std::int64_t lines = 0;       //!< lines read, blank ones included
  std::int64_t applied = 0;     //!< lines that committed a revision
  std::int64_t duplicates = 0;  //!< frames skipped: seq not above the source's last
  std::int64_t unchanged = 0;   //!< valid lines that changed nothing (mode lines, same map)
  std::int64_t rejected = 0;
  std::int64_t first_revision = 0, last_revision = 0;  //!< 0 when nothing was applied
  //! Applied frames per source, in exploration ([0]) and tracking ([1]).
  std::map<std::string, std::array<std::int64_t, 2>> frames_by_mode;
  std::optional<double> newest_stamp;  //!< of the frames applied: now minus it is the lag
  double seconds = 0;
};

struct IngestCallbacks {
  std::function<void(const InputError&)> on_reject;    //!< may be empty
  std::function<void(const ApplyResult&)> on_applied;  //!< may be empty
  //! Each change of a mode, with the line that made it; may be empty.
  std::function<void(const ModeSwitch&, std::int64_t line_no)> on_mode_switch;
};

//! Lines longer than this are rejected without being parsed.
constexpr std::size_t kMaxLineBytes = 64 << 20;

//! Applies lines one at a time, in arrival order: the contract above, for any reader of bytes
//! (ingest_stream below; the daemon's files, pipes and sockets).
class StreamIngester {
 public:
  StreamIngester(Store& store, SceneUpdater& updater, IngestOptions options,
                 IngestCallbacks callbacks);
  //! One line without its '\n'; `length` > kMaxLineBytes: `text` is only its start (see
  //! LineSplitter). Blank lines count as lines and do nothing.
  void consume(std::string_view text, std::size_t length, std::int64_t line_no);
  const IngestSummary& summary() const { return summary_; }

 private:
  //! Counts, records in dead_letters and reports a line that was not applied.
  // `length`: the whole line's; `text` may be only its start.
  void reject(std::string_view text, std::size_t length, const InputError& error);
  Store& store_;
  SceneUpdater& updater_;
  IngestOptions options_;
  IngestCallbacks callbacks_;
  IngestSummary summary_;
};

IngestSummary ingest_stream(std::istream& in, Store& store, SceneUpdater& updater,
                            const IngestOptions& options, const IngestCallbacks& callbacks);

//! Number of lines in a file (for progress); 0 if it cannot be read.
std::int64_t count_lines(const std::filesystem::path& path);

}  // namespace lost3dsg
