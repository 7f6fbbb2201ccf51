// lost3dsg export DB --format json [--at-seq N | --at-revision R] [--provenance]
#include <iostream>

#include "cli/commands.h"
#include "cli/options.h"
#include "engine/export/scene_export.h"

namespace lost3dsg::cli {

namespace {

struct ExportArgs {
  std::string db;
  std::string format = "json";
  bool provenance = false;
  bool pretty = false;
  RevisionOptions revision;
};

}  // namespace

void add_export_command(CLI::App& app, int& exit_status) {
  auto args = std::make_shared<ExportArgs>();
  CLI::App* command = app.add_subcommand(
      "export", "Print the scene graph (rooms -> surfaces -> objects) at a revision as JSON");
  command->add_option("DB", args->db, "database file")->required();
  command->add_option("--format", args->format, "output format")
      ->check(CLI::IsMember({"json"}))
      ->capture_default_str();
  command->add_flag("--provenance", args->provenance,
                    "list each object's detections as [seq, index in the frame]");
  command->add_flag("--pretty", args->pretty, "indent the JSON");
  args->revision.add_to(*command);
  command->callback([args, &exit_status] {
    exit_status = guarded([&] {
      Store store = Store::open(args->db, OpenMode::kReadOnly);
      ExportOptions options{args->revision.resolve(store), args->provenance};
      std::cout << (args->pretty ? export_scene(store, options).dump(2)
                                 : export_scene_json(store, options))
                << '\n';
      return 0;
    });
  });
}

}  // namespace lost3dsg::cli
