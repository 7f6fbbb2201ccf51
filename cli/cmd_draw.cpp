// lost3dsg draw DB [--map FILE.png] [--graph FILE.dot|.svg|.png|.pdf]
//                  [--at-seq N | --at-revision R | --changes REV1 REV2] [--camera-path]
//                  [--view-cones]
// Pictures of the scene (engine/draw/scene_drawing.h, docs/planning.md "Pictures"): the files are
// checked before the database is opened, which is opened read-only; maps are drawn by
// lost3dsg-images (cli/images.h).
#include <iostream>

#include "cli/commands.h"
#include "cli/images.h"
#include "cli/options.h"
#include "engine/draw/scene_drawing.h"

namespace lost3dsg::cli {

namespace {

struct DrawArgs {
  std::string db;
  std::optional<std::string> map;
  std::optional<std::string> graph;
  RevisionOptions revision;
  std::vector<std::int64_t> changes;  //!< REV1 REV2, or empty
  bool camera_path = false;
  bool view_cones = false;
};

//! No picture asked for, or a map's option without the map: said on standard error.
bool usage_error(const DrawArgs& args) {
  if (!args.map && !args.graph) {
    std::cerr << "lost3dsg: draw: nothing to draw: give --map FILE.png or --graph FILE.dot\n";
    return true;
  }
  for (const auto& [given, option] :
       {std::pair(args.camera_path, "--camera-path"), std::pair(args.view_cones, "--view-cones")}) {
    if (given && !args.map) {
      std::cerr << "lost3dsg: draw: " << option << " is drawn on the map: give --map FILE.png\n";
      return true;
    }
  }
  return false;
}

int run_draw(const DrawArgs& args) {
  if (args.map) check_map_file(*args.map);
  if (args.graph) check_graph_file(*args.graph);
  Store store = Store::open(args.db, OpenMode::kReadOnly);
  DrawOptions options;
  if (args.changes.empty()) {
    options.revision = args.revision.resolve(store);
  } else {
    options.since = args.changes[0];
    options.revision = args.changes[1];
  }
  options.camera_path = args.camera_path;
  options.view_cones = args.view_cones;
  if (args.map) map_writer()(store, options, *args.map);
  if (args.graph) write_graph(store, options, *args.graph);
  return 0;
}

}  // namespace

void add_draw_command(CLI::App& app, int& exit_status) {
  auto args = std::make_shared<DrawArgs>();
  CLI::App* command = app.add_subcommand(
      "draw",
      "Draw the scene at a revision: a top-down map (PNG) or the graph rooms -> surfaces -> "
      "objects (Graphviz DOT), with the changes between two revisions (docs/planning.md)");
  command->add_option("DB", args->db, "database file")->required();
  command->add_option("--map", args->map, "write the top-down map to this .png file");
  command->add_option("--graph", args->graph,
                      "write the graph to this .dot file (.svg, .png, .pdf: rendered by "
                      "Graphviz's dot)");
  args->revision.add_to(*command);
  command
      ->add_option("--changes", args->changes,
                   "the scene at REV2 with what changed after REV1 marked: moves, removals, "
                   "additions")
      ->expected(2)
      ->type_name("REV")
      ->excludes(command->get_option("--at-seq"))
      ->excludes(command->get_option("--at-revision"));
  command->add_flag("--camera-path", args->camera_path,
                    "map: the camera positions of the frames (after REV1 with --changes)");
  command->add_flag("--view-cones", args->view_cones,
                    "map: each such frame's view (its frustum from near to far) on the floor");
  command->callback([args, &exit_status] {
    if (usage_error(*args)) {
      exit_status = 2;
      return;
    }
    exit_status = guarded([&] { return run_draw(*args); });
  });
}

}  // namespace lost3dsg::cli
