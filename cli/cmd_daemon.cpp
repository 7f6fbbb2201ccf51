// lost3dsg daemon DB --input PATH | --listen unix:PATH : the long-running ingest on the robot
// (ingest/daemon.h, docs/running-on-a-robot.md).
#include <cstdio>

#include "cli/commands.h"
#include "cli/options.h"
#include "engine/base/text.h"
#include "engine/tracking/scene_update.h"
#include "ingest/daemon.h"

namespace lost3dsg::cli {

namespace {

struct DaemonArgs {
  std::string db;
  std::string input;
  std::string listen;
  std::string base_dir;
  std::string sync = "normal";
  double progress = 10;
  std::string keep_observations;
  std::string compact_every = "1h";
  WaitOptions wait;
  ProfileOptions profile;
};

void say(const std::string& line) {
  std::fprintf(stderr, "%s\n", text::printable(line).c_str());
  std::fflush(stderr);
}

int run_daemon_command(const DaemonArgs& args) {
  hold_daemon_signals();  // a SIGTERM while the store opens and the models load ends it cleanly
  DaemonOptions options;
  options.input = args.input;
  if (!args.listen.empty()) {
    if (args.listen.rfind("unix:", 0) != 0 || args.listen.size() == 5) {
      std::fprintf(stderr, "daemon: --listen: expected unix:PATH, got '%s'\n", args.listen.c_str());
      return 2;
    }
    options.listen = args.listen.substr(5);
  }
  options.base_dir = !args.base_dir.empty() ? std::filesystem::path(args.base_dir)
                     : args.input.empty() || args.input == "-"
                         ? std::filesystem::current_path()
                         : std::filesystem::path(args.input).parent_path();
  options.progress_interval = args.progress;
  if (!args.keep_observations.empty()) {
    options.keep_observations = parse_duration(args.keep_observations, "--keep-observations");
    options.compact_interval = parse_duration(args.compact_every, "--compact-every");
  }

  UpdateConfig config = args.profile.load();
  Store store = Store::open(args.db, OpenMode::kCreate, args.wait.writer_wait("daemon", args.db));
  store.set_sync(args.sync == "full" ? Sync::kFull : Sync::kNormal);
  SceneUpdater updater(store, config);
  const std::string from = options.listen.empty() ? args.input : args.listen;
  say("daemon: " + args.db + ": reading " + from + " (pid " + std::to_string(getpid()) +
      ", synchronous " + args.sync + ")");
  DaemonCallbacks callbacks;
  callbacks.ingest.on_reject = [&](const InputError& error) {
    say("daemon: " + from + ": " + error.to_string());
  };
  callbacks.log = [](const std::string& line) { say("daemon: " + line); };
  const IngestSummary summary = run_daemon(store, updater, options, callbacks);
  say("daemon: " + args.db + ": stopped after " + std::to_string(summary.lines) + " lines, " +
      std::to_string(summary.applied) + " applied, " + std::to_string(summary.rejected) +
      " rejected");
  return 0;
}

}  // namespace

void add_daemon_command(CLI::App& app, int& exit_status) {
  auto args = std::make_shared<DaemonArgs>();
  CLI::App* command = app.add_subcommand(
      "daemon",
      "Apply JSON Lines frames (docs/ingest-format.md) to DB as they arrive, until SIGTERM");
  command->add_option("DB", args->db, "database file (created if missing)")->required();
  auto* input = command->add_option(
      "--input", args->input,
      "a file to follow (appends, rotation, truncation), a named pipe, or '-' (standard input)");
  auto* listen = command->add_option("--listen", args->listen,
                                     "unix:PATH: a Unix socket to create; one line is one message");
  input->excludes(listen);
  command->add_option("--base-dir", args->base_dir,
                      "folder of relative depth image paths (default: the input file's folder, "
                      "else the current one)");
  command->add_option("--sync", args->sync, "normal (default) or full: what a commit survives")
      ->check(CLI::IsMember({"normal", "full"}));
  command
      ->add_option("--progress", args->progress,
                   "seconds between progress lines on standard error (0: on SIGUSR1 only)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  auto* keep = command->add_option(
      "--keep-observations", args->keep_observations,
      "compact observations older than this (30d, 12h) at the start, every --compact-every and "
      "at the end, as `lost3dsg compact` does without its VACUUM");
  command
      ->add_option("--compact-every", args->compact_every, "time between compactions (default 1h)")
      ->needs(keep);
  args->wait.add_to(*command);
  args->profile.add_to(*command);
  command->callback([args, command, &exit_status] {
    if (args->input.empty() && args->listen.empty()) {
      std::fprintf(stderr, "daemon: one of --input or --listen is required\n%s",
                   command->help().c_str());
      exit_status = 2;
      return;
    }
    exit_status = guarded([&] { return run_daemon_command(*args); });
  });
}

}  // namespace lost3dsg::cli
