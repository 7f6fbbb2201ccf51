// ingest/daemon.h: the long-running ingest on the robot (docs/running-on-a-robot.md). Lines arrive
// from a file that grows, a named pipe, standard input or a Unix domain socket and are applied as
// ingest_stream applies them: one transaction per frame, in arrival order; a bad line goes to
// dead_letters and the daemon goes on.
// Contract: SIGTERM and SIGINT end the daemon after the line being applied (the signals are
// blocked and read through a signalfd while it runs); SIGUSR1 prints the progress line at once.
// A followed file resumes where the last run stopped (table input_positions); what the store
// cannot do (disk full, I/O) ends the daemon by throwing.
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "ingest/ingest.h"

namespace lost3dsg {

struct DaemonOptions {
  //! A regular file (followed like `tail -F`: appends, rotation by rename, truncation), a named
  //! pipe, or "-" (standard input: its end ends the daemon). Empty: `listen` instead.
  std::string input;
  //! A Unix domain socket path to create: any number of writers, one line is one message. The
  //! socket file has mode 0660 and is removed on exit.
  std::filesystem::path listen;
  std::filesystem::path base_dir;  //!< depth image paths are relative to it
  double progress_interval = 10;   //!< seconds between progress lines; 0: on SIGUSR1 only
  double poll_interval = 0.2;      //!< how often a followed file is checked for growth
  //! Compacts the observations older than this many seconds (engine/store/compaction.h) at the
  //! start, every `compact_interval` seconds and at the end, between two lines; none: never.
  //! `lost3dsg compact` cannot run beside a daemon, which holds the writer lock for months.
  std::optional<double> keep_observations;
  double compact_interval = 3600;
};

struct DaemonCallbacks {
  IngestCallbacks ingest;
  //! One line for the operator (standard error): progress ("1520 applied, 3 rejected, 12
  //! duplicates, 0 unchanged; lag 0.31 s; 28.4 frames/s"), the input's rotation or truncation.
  std::function<void(const std::string&)> log;
};

//! Blocks SIGTERM, SIGINT and SIGUSR1 from now on, so that a stop during the start (opening the
//! store, loading models) is taken as soon as run_daemon runs, and ends it cleanly. Call first.
void hold_daemon_signals();

//! Runs until a stop signal, or the end of standard input; returns what was done.
IngestSummary run_daemon(Store& store, SceneUpdater& updater, const DaemonOptions& options,
                         const DaemonCallbacks& callbacks);

}  // namespace lost3dsg
