// tests/support/end_to_end.h: what the end-to-end tests (tests/*_test.cpp, which drive the
// lost3dsg binary) read back: a file's lines, the exported scene, one figure of the database.
#pragma once

#include <gtest/gtest.h>

#include <unistd.h>
#include <chrono>

#include <filesystem>
#include <functional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "engine/store/store.h"
#include "tests/support/test_support.h"

namespace lost3dsg::testing {

inline std::vector<std::string> read_lines(const std::filesystem::path& file) {
  std::vector<std::string> lines;
  std::istringstream in(read_file(file));
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

//! `lost3dsg export DB --format json --provenance`; a failure of the test if it fails.
inline std::string export_text(const std::filesystem::path& db) {
  const CommandResult result = run_lost3dsg("export " + quoted(db) + " --format json --provenance");
  if (result.status != 0) ADD_FAILURE() << "export " << db << ": " << result.err;
  return result.out;
}

//! The first column of the first row of `sql` on the database, read-only; -1 while the database
//! cannot be read (not created yet by the process under test).
inline std::int64_t query_int(const std::filesystem::path& db, const std::string& sql) {
  try {
    Store store = Store::open(db, OpenMode::kReadOnly);
    auto stmt = store.db().prepare(sql);
    return stmt.step() ? stmt.column_int(0) : -1;
  } catch (const std::exception&) {
    return -1;
  }
}

//! Starts `lost3dsg ARGS` in the background (ARGS is shell text), standard input from the file
//! `input`, standard error appended to `err`; returns its pid (the shell execs it: the same pid).
inline pid_t start_lost3dsg(const std::string& args, const std::filesystem::path& input,
                            const std::filesystem::path& err) {
  const std::string command = "exec " + quoted(lost3dsg_binary()) + " " + args + " <" +
                              quoted(input) + " 2>>" + quoted(err);
  const pid_t pid = fork();
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", command.c_str(), nullptr);
    _exit(127);
  }
  return pid;
}

//! Frames applied, and distinct (source, seq) among them: equal when none was applied twice.
inline const std::string kFrameRevisions = "SELECT count(*) FROM revisions WHERE kind = 'frame'";
inline const std::string kDistinctFrames =
    "SELECT count(*) FROM (SELECT DISTINCT source, seq FROM revisions WHERE kind = 'frame')";

//! Waits up to 60 s for `done`; false if it never came.
inline bool eventually(const std::function<bool()>& done) {
  for (int i = 0; i < 1200; ++i) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

}  // namespace lost3dsg::testing
