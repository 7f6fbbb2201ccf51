// query/command.h: one query from the command line (`lost3dsg query`, `lost3dsg history`):
// open the database read-only, answer, print the table or the JSON, map the outcome to the exit
// status of docs/export-format.md. Kept out of cli/ so that both commands share it.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>

#include "engine/tracking/update_config.h"

namespace lost3dsg::query {

struct CommandOptions {
  bool json = false;                        //!< --json: the JSON answer, one line
  bool pretty = false;                      //!< --pretty: the JSON indented
  bool explain = false;                     //!< --explain: print the plan instead of answering
  std::optional<std::int64_t> at_seq;       //!< --at-seq N (when the text has no time clause)
  std::optional<std::int64_t> at_revision;  //!< --at-revision R
  std::optional<double> now;                //!< --now STAMP: "ago" counts from this
  //! --limit N: most results of a ranked answer and most nodes of a history or why; absent:
  //! QueryOptions' defaults (10 and 3).
  std::optional<std::size_t> limit;
  std::string scorer = "auto";  //!< --scorer NAME (query/phrase_scorer.h)
  UpdateConfig config;          //!< --profile, --config: what the phrase scorer compares with
};

//! Answers `text` on `db`. Returns 0 (answered; no results is still 0), 1 (the query cannot be
//! parsed or resolved: the message with a caret went to `err`), 2 (a time clause in the text
//! and --at-seq/--at-revision that mean different revisions; both meaning the same is fine). Other
//! failures (no such file, not a lost3dsg database) throw std::runtime_error for the caller's
//! guard.
int run_command(const std::filesystem::path& db, std::string_view text,
                const CommandOptions& options, std::ostream& out, std::ostream& err);

}  // namespace lost3dsg::query
