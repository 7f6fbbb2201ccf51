// lost3dsg ingest DB FILE... : apply JSON Lines streams (docs/ingest-format.md) to a database.
#include <cstdio>
#include <fstream>
#include <iostream>

#include "cli/commands.h"
#include "cli/options.h"
#include "engine/base/text.h"
#include "engine/store/scene_reader.h"
#include "engine/tracking/scene_update.h"
#include "ingest/ingest.h"

namespace lost3dsg::cli {

namespace {

struct IngestArgs {
  std::string db;
  std::vector<std::string> files;
  bool verbose = false;
  bool quiet = false;
  WaitOptions wait;
  ProfileOptions profile;
};

// Prints what one revision did, one line per event: "rev 7 seq 5: spawn #4 hammer: <reason>",
// then the detections that made no event: they wait for a second sighting (docs/scene-update.md).
void print_revision(Store& store, std::int64_t revision) {
  const SceneReader reader(store);
  for (const EventRow& event : reader.events_at(revision)) {
    const std::string seq = event.seq ? "seq " + std::to_string(*event.seq) : "map";
    std::printf("rev %lld %s: %-9s #%lld %s: %s\n", static_cast<long long>(event.rev), seq.c_str(),
                event.kind.c_str(), static_cast<long long>(event.node_id), event.label.c_str(),
                event.reason.c_str());
  }
  for (const StoredObservation& pending : reader.pending_observations(revision)) {
    std::printf("rev %lld seq %lld: %-9s %s (confidence %.2f): waits for a second sighting\n",
                static_cast<long long>(pending.rev), static_cast<long long>(pending.seq), "pending",
                pending.detection.label.c_str(), pending.detection.confidence.value_or(0.0));
  }
}

int run_ingest(const IngestArgs& args) {
  UpdateConfig config = args.profile.load();
  Store store = Store::open(args.db, OpenMode::kCreate, args.wait.writer_wait("ingest", args.db));
  SceneUpdater updater(store, config);
  std::int64_t rejected = 0;
  for (const std::string& file : args.files) {
    std::ifstream file_stream;
    std::istream* in = &std::cin;
    IngestOptions options{file, {}, !args.quiet, 0};
    if (file != "-") {
      file_stream.open(file, std::ios::binary);
      if (!file_stream) throw std::runtime_error(file + ": cannot read");
      in = &file_stream;
      options.base_dir = std::filesystem::path(file).parent_path();
      options.total_lines = options.progress ? count_lines(file) : 0;
    }
    IngestCallbacks callbacks;
    callbacks.on_reject = [&](const InputError& error) {
      std::fprintf(stderr, "%s: %s\n", file.c_str(), text::printable(error.to_string()).c_str());
    };
    if (args.verbose) {
      callbacks.on_applied = [&](const ApplyResult& result) {
        print_revision(store, result.revision);
      };
      callbacks.on_mode_switch = [&](const ModeSwitch& change, std::int64_t line_no) {
        std::printf("line %lld: mode of %s: %s -> %s\n", static_cast<long long>(line_no),
                    change.source ? ("source " + *change.source).c_str() : "sources not seen yet",
                    to_string(change.from), to_string(change.to));
      };
    }
    IngestSummary summary = ingest_stream(*in, store, updater, options, callbacks);
    std::fflush(stdout);  // the summary follows the events it summarises
    rejected += summary.rejected;
    std::string revisions = summary.applied == 0
                                ? "no new revision"
                                : "revisions " + std::to_string(summary.first_revision) + ".." +
                                      std::to_string(summary.last_revision);
    std::fprintf(stderr,
                 "ingest: %s: %lld lines, %lld applied (%s), %lld duplicates skipped, "
                 "%lld unchanged, %lld rejected, %.2f s\n",
                 file.c_str(), static_cast<long long>(summary.lines),
                 static_cast<long long>(summary.applied), revisions.c_str(),
                 static_cast<long long>(summary.duplicates),
                 static_cast<long long>(summary.unchanged),
                 static_cast<long long>(summary.rejected), summary.seconds);
    // Frames per source and mode: a stream that never tracks shows here (docs/ingest-format.md).
    for (const auto& [source, frames] : summary.frames_by_mode) {
      std::fprintf(stderr, "ingest: %s: %s: %lld exploration, %lld tracking\n", file.c_str(),
                   source.c_str(), static_cast<long long>(frames[0]),
                   static_cast<long long>(frames[1]));
    }
  }
  return rejected > 0 ? 1 : 0;
}

}  // namespace

void add_ingest_command(CLI::App& app, int& exit_status) {
  auto args = std::make_shared<IngestArgs>();
  CLI::App* command = app.add_subcommand(
      "ingest", "Apply JSON Lines frames (docs/ingest-format.md) to DB, creating it if missing");
  command->add_option("DB", args->db, "database file")->required();
  command->add_option("FILE", args->files, "JSON Lines files; '-' reads standard input")
      ->required();
  command->add_flag("-v,--verbose", args->verbose, "print every change (event) as it is made");
  command->add_flag("-q,--quiet", args->quiet, "no progress line");
  args->wait.add_to(*command);
  args->profile.add_to(*command);
  command->callback(
      [args, &exit_status] { exit_status = guarded([&] { return run_ingest(*args); }); });
}

}  // namespace lost3dsg::cli
