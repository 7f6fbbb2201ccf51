#include <malloc.h>

#include <cstdio>
#include <exception>
#include <string>
#include <string_view>

#include "cli/commands.h"
#include "engine/base/text.h"
#include "query/parser.h"

namespace lost3dsg::cli {

int guarded(const std::function<int()>& body) {
  try {
    return body();
  } catch (const std::exception& error) {
    // A server's error body or a stored name may hold control characters: shown, not sent.
    std::fprintf(stderr, "lost3dsg: error: %s\n",
                 text::printable(error.what(), /*keep_newlines=*/true).c_str());
    return 1;
  } catch (...) {
    std::fprintf(stderr, "lost3dsg: error: an unknown exception\n");
    return 1;
  }
}

namespace {

// A first argument that names no command is a usage error that says which command was meant;
// CLI11 would only say that a subcommand is required.
bool refuse_unknown_command(const CLI::App& app, int argc, char** argv) {
  if (argc < 2 || argv[1][0] == '-') return false;
  const std::string_view word = argv[1];
  std::string nearest;
  std::size_t nearest_distance = 3;  // further than 2 edits is no suggestion
  for (const CLI::App* command : app.get_subcommands({})) {
    if (command->get_name() == word) return false;
    const std::size_t distance = query::edit_distance(word, command->get_name());
    if (distance < nearest_distance) nearest = command->get_name(), nearest_distance = distance;
  }
  std::fprintf(stderr, "lost3dsg: unknown command '%s'%s\nRun with --help for the commands.\n",
               argv[1], nearest.empty() ? "" : (" (did you mean '" + nearest + "'?)").c_str());
  return true;
}

int run(int argc, char** argv) {
  // SQLite allocates and frees ~90 KB per write statement (its statement journal bitmap); with
  // glibc's default 128 KB trim threshold every free shrank the heap and the next statement grew
  // it again. Keeping 64 MB made ingest 5x faster (10.4 s -> 2.1 s for 1,000 frames).
  mallopt(M_TRIM_THRESHOLD, 64 << 20);
  CLI::App app{"lost3dsg: a persistent spatio-semantic scene graph database for robots"};
  // LOST3DSG_VERSION: the project's version in CMakeLists.txt (cmake/install.cmake).
  app.set_version_flag("--version", "lost3dsg " LOST3DSG_VERSION);
  app.require_subcommand(1);
  int exit_status = 0;
  // In the order --help lists them.
  for (auto add : {add_bench_command, add_check_command, add_compact_command, add_daemon_command,
                   add_draw_command, add_embed_command, add_eval_command, add_export_command,
                   add_history_command, add_import_command, add_ingest_command, add_models_command,
                   add_perceive_command, add_query_command, add_shell_command, add_sim_command,
                   add_similarity_command}) {
    add(app, exit_status);
  }
  if (refuse_unknown_command(app, argc, argv)) return 2;
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    // CLI11 reports --help as a "success" parse error; usage errors exit 2 (docs/export-format.md).
    int status = app.exit(error);
    return status == 0 ? 0 : 2;
  }
  return exit_status;
}

}  // namespace

}  // namespace lost3dsg::cli

int main(int argc, char** argv) {
  return lost3dsg::cli::guarded([&] { return lost3dsg::cli::run(argc, argv); });
}
