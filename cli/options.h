// cli/options.h: options shared by several commands, parsed the same way everywhere.
#pragma once

#include <CLI/CLI.hpp>

#include <cstdint>
#include <optional>
#include <string>

#include "engine/store/store.h"
#include "engine/tracking/update_config.h"

namespace lost3dsg::cli {

//! "30d", "12h", "90m", "45s", "2w", "1.5h" (a non-negative number and its unit) in seconds.
//! Throws std::runtime_error naming `option` and the text otherwise.
double parse_duration(const std::string& text, const std::string& option);

//! --profile NAME and --config FILE.
struct ProfileOptions {
  std::string profile = "default";
  std::string config_file;
  void add_to(CLI::App& command);
  UpdateConfig load() const;
};

//! --wait SECONDS of a command that writes: how long to wait for another writer of the database,
//! saying so on standard error ("COMMAND: DB: waiting for the writer pid N"); 0 refuses at once.
struct WaitOptions {
  double seconds = 0;
  void add_to(CLI::App& command);
  WriterWait writer_wait(const std::string& command, const std::string& db) const;
};

//! --at-seq N | --at-revision R (mutually exclusive; neither: the head revision).
struct RevisionOptions {
  std::optional<std::int64_t> at_seq;
  std::optional<std::int64_t> at_revision;
  void add_to(CLI::App& command);
  //! The revision asked for; throws std::runtime_error when it does not exist.
  std::int64_t resolve(Store& store) const;
};

}  // namespace lost3dsg::cli
