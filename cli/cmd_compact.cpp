// lost3dsg compact DB --keep-observations DURATION: strips the detections' texts of sightings
// older than the retention and gives the space back (engine/store/compaction.h).
#include <cstdio>

#include "cli/commands.h"
#include "cli/options.h"
#include "engine/store/compaction.h"

namespace lost3dsg::cli {

namespace {

struct CompactArgs {
  std::string db;
  std::string keep;
  bool vacuum = true;
  WaitOptions wait;
};

int run_compact(const CompactArgs& args) {
  const double keep = parse_duration(args.keep, "--keep-observations");
  Store store =
      Store::open(args.db, OpenMode::kExisting, args.wait.writer_wait("compact", args.db));
  const std::int64_t before = store.file_bytes();
  const Compaction done = compact_observations(store, keep);
  if (args.vacuum) vacuum_file(store);
  const std::int64_t after = store.file_bytes();
  if (!done.through_revision) {
    std::fprintf(stderr, "compact: %s: no frame is older than %s: nothing to compact\n",
                 args.db.c_str(), args.keep.c_str());
  } else {
    std::fprintf(stderr,
                 "compact: %s: %lld observations through revision %lld (seq %lld) stripped of "
                 "their texts; %lld texts no longer needed dropped from the embedding cache\n",
                 args.db.c_str(), static_cast<long long>(done.observations),
                 static_cast<long long>(*done.through_revision),
                 static_cast<long long>(done.through_seq.value_or(-1)),
                 static_cast<long long>(done.cached_texts));
  }
  std::fprintf(stderr, "compact: %s: %.1f MB -> %.1f MB%s\n", args.db.c_str(),
               static_cast<double>(before) / 1e6, static_cast<double>(after) / 1e6,
               args.vacuum ? "" : " (not vacuumed: the freed pages are reused by later frames)");
  return 0;
}

}  // namespace

void add_compact_command(CLI::App& app, int& exit_status) {
  auto args = std::make_shared<CompactArgs>();
  CLI::App* command = app.add_subcommand(
      "compact",
      "Strip the detections' texts of sightings older than a retention; every revision's scene "
      "stays exact (docs/schema.md, \"Compaction\")");
  command->add_option("DB", args->db, "database file")->required()->check(CLI::ExistingFile);
  command
      ->add_option("--keep-observations", args->keep,
                   "keep whole the observations of this span before the newest frame (30d, 12h)")
      ->required();
  command->add_flag("!--no-vacuum", args->vacuum,
                    "keep the file's size (the freed pages are reused by later frames)");
  args->wait.add_to(*command);
  command->callback(
      [args, &exit_status] { exit_status = guarded([&] { return run_compact(*args); }); });
}

}  // namespace lost3dsg::cli
