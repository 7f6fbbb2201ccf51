// lost3dsg export DB [--format json|planner|sayplan|conceptgraphs|spark_dsg]
//                    [--at-seq N | --at-revision R]
//   json: [--provenance]
//   planner: [--max-tokens N] [--focus PHRASE] [--expand ROOM...] [--collapse] [--since REV]
//            [--now STAMP] [--scorer NAME]
//   sayplan: [--expand ROOM...] [--collapse]
#include <algorithm>
#include <iostream>

#include "cli/commands.h"
#include "cli/options.h"
#include "engine/export/planner_export.h"
#include "engine/export/planner_formats.h"
#include "engine/export/scene_export.h"
#include "engine/export/spark_dsg.h"
#include "query/error.h"
#include "query/executor.h"
#include "query/parser.h"

namespace lost3dsg::cli {

namespace {

struct ExportArgs {
  std::string db;
  std::string format = "json";
  bool provenance = false;
  bool pretty = false;
  RevisionOptions revision;
  // --format planner
  std::optional<std::int64_t> max_tokens;
  std::optional<std::string> focus;
  std::vector<std::string> expand;
  bool collapse = false;
  std::optional<std::int64_t> since;
  std::optional<double> now;
  std::string scorer = "auto";
};

//! The nodes the query layer locates for `phrase` ("find PHRASE") at `revision`, best first.
std::vector<std::int64_t> find_focus(Store& store, const std::string& phrase, std::int64_t revision,
                                     const std::string& scorer_name) {
  std::string fallback;
  const std::unique_ptr<query::PhraseScorer> scorer = query::make_scorer(scorer_name, &fallback);
  if (!fallback.empty())
    std::cerr << "lost3dsg: note: --focus matches words lexically, the similarity models are not "
                 "installed ("
              << fallback << ")\n";
  const std::string text = "find " + phrase;
  query::QueryOptions options;
  options.at = query::TimeRef{query::TimeRef::Kind::kRevision, revision, 0, {}, {}};
  std::vector<std::int64_t> ids;
  try {
    query::QueryEngine engine(store, *scorer);
    for (const query::NodeHit& hit : engine.ask(text, options).results) ids.push_back(hit.id);
  } catch (const query::QueryError& error) {
    throw std::runtime_error("--focus \"" + phrase + "\": " + query::format_error(text, error));
  }
  return ids;
}

int run_planner(const ExportArgs& args) {
  Store store = Store::open(args.db, OpenMode::kReadOnly);
  PlannerOptions options;
  options.revision = args.revision.resolve(store);
  options.now = args.now;
  options.max_tokens = args.max_tokens;
  options.expand = args.expand;
  options.collapse = args.collapse;
  options.since = args.since;
  if (args.focus) {
    options.focus_phrase = args.focus;
    options.focus = find_focus(store, *args.focus, options.revision, args.scorer);
  }
  std::cout << export_planner(store, options).dump(args.pretty ? 2 : -1) << '\n';
  return 0;
}

void add_planner_options(CLI::App& command, ExportArgs& args) {
  command
      .add_option("--max-tokens", args.max_tokens,
                  "planner: fit this many tokens, collapsing the least relevant rooms first")
      ->check(CLI::PositiveNumber);
  command.add_option("--focus", args.focus,
                     "planner: what the query layer finds for this phrase, its surface and room "
                     "stay expanded");
  command.add_option("--expand", args.expand,
                     "planner, sayplan: rooms always shown in full (names)");
  command.add_flag("--collapse", args.collapse,
                   "planner: rooms not expanded or focused show counts per label only; "
                   "sayplan: only rooms and poses");
  command.add_option("--since", args.since,
                     "planner: only what was added, moved, changed or removed after this "
                     "revision");
  command.add_option("--now", args.now,
                     "planner: Unix seconds \"seen_s_ago\" counts from (default: the last frame)");
  command.add_option("--scorer", args.scorer, "planner: how --focus matches phrases")
      ->check(CLI::IsMember(query::scorer_names()))
      ->capture_default_str();
}

//! An option given with a format it does not apply to: a usage error, said on standard error.
bool options_misplaced(const CLI::App& command, const ExportArgs& args) {
  struct Applies {
    const char* option;
    std::vector<std::string> formats;
  };
  static const Applies kOptions[] = {{"--provenance", {"json"}},
                                     {"--max-tokens", {"planner"}},
                                     {"--focus", {"planner"}},
                                     {"--since", {"planner"}},
                                     {"--now", {"planner"}},
                                     {"--scorer", {"planner"}},
                                     {"--expand", {"planner", "sayplan"}},
                                     {"--collapse", {"planner", "sayplan"}}};
  for (const Applies& applies : kOptions) {
    if (command.count(applies.option) == 0) continue;
    if (std::find(applies.formats.begin(), applies.formats.end(), args.format) !=
        applies.formats.end())
      continue;
    std::cerr << "lost3dsg: export: " << applies.option << " does not apply to --format "
              << args.format << "\n";
    return true;
  }
  return false;
}

//! The scene in another tool's format (engine/export/planner_formats.h, spark_dsg.h).
int run_other_format(const ExportArgs& args) {
  Store store = Store::open(args.db, OpenMode::kReadOnly);
  const std::int64_t revision = args.revision.resolve(store);
  nlohmann::json doc;
  if (args.format == "sayplan") {
    doc = export_sayplan(store, {revision, args.collapse, args.expand});
  } else if (args.format == "conceptgraphs") {
    doc = export_conceptgraphs(store, revision);
  } else {
    doc = export_spark_dsg(store, revision);
  }
  std::cout << doc.dump(args.pretty ? 2 : -1) << '\n';
  return 0;
}

}  // namespace

void add_export_command(CLI::App& app, int& exit_status) {
  auto args = std::make_shared<ExportArgs>();
  CLI::App* command = app.add_subcommand(
      "export",
      "Print the scene graph (rooms -> surfaces -> objects) at a revision: the full JSON, or "
      "the compact planner JSON within a token budget (docs/planning.md)");
  command->add_option("DB", args->db, "database file")->required();
  command
      ->add_option("--format", args->format,
                   "output format: json (complete), planner (compact, in a budget), sayplan, "
                   "conceptgraphs, spark_dsg (Hydra's scene graph, 1.1.3)")
      ->check(CLI::IsMember({"json", "planner", "sayplan", "conceptgraphs", "spark_dsg"}))
      ->capture_default_str();
  command->add_flag("--provenance", args->provenance,
                    "json: list each object's detections as [seq, index in the frame]");
  command->add_flag("--pretty", args->pretty, "indent the JSON");
  args->revision.add_to(*command);
  add_planner_options(*command, *args);
  command->callback([args, command, &exit_status] {
    if (options_misplaced(*command, *args)) {
      exit_status = 2;
      return;
    }
    exit_status = guarded([&] {
      if (args->format == "planner") return run_planner(*args);
      if (args->format != "json") return run_other_format(*args);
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
