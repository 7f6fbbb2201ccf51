// lost3dsg import DB FILE --format spark_dsg: a spark_dsg graph (ours, or Hydra's rooms and
// objects) into the database as a prior map, one revision (docs/planning.md, "spark_dsg").
#include <fstream>
#include <iostream>
#include <sstream>

#include "cli/commands.h"
#include "cli/options.h"
#include "engine/export/spark_dsg.h"

namespace lost3dsg::cli {

namespace {

struct ImportArgs {
  std::string db;
  std::string file;
  std::string format = "spark_dsg";
  WaitOptions wait;
};

//! The file's graph, read and checked before the database is opened, so that a file refused
//! leaves the database as it was (not even created).
ImportedGraph read_graph(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error(file + ": cannot read");
  nlohmann::json json;
  try {
    json = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& error) {
    throw std::runtime_error(file + ": not JSON (" + error.what() + ")");
  }
  try {
    return parse_spark_dsg(json);
  } catch (const SparkDsgError& error) {
    throw std::runtime_error(file + ": " + error.what());
  }
}

int run_import(const ImportArgs& args) {
  const ImportedGraph graph = read_graph(args.file);
  Store store = Store::open(args.db, OpenMode::kCreate, args.wait.writer_wait("import", args.db));
  const std::string reason = "imported from spark_dsg " + graph.version + " file " + args.file;
  std::int64_t revision = 0;
  try {
    revision = import_spark_dsg(store, graph, reason);
  } catch (const SparkDsgError& error) {
    throw std::runtime_error(args.file + ": " + error.what());
  }
  std::size_t counts[3] = {};
  for (const ImportedNode& node : graph.nodes) ++counts[static_cast<int>(node.node.layer)];
  std::cerr << "import: " << args.file << ": revision " << revision << ": " << counts[0]
            << " rooms, " << counts[1] << " surfaces, " << counts[2] << " objects";
  for (const std::string& skipped : graph.skipped) std::cerr << "; skipped " << skipped;
  std::cerr << '\n';
  return 0;
}

}  // namespace

void add_import_command(CLI::App& app, int& exit_status) {
  auto args = std::make_shared<ImportArgs>();
  CLI::App* command = app.add_subcommand(
      "import",
      "Add a scene graph file (spark_dsg JSON: ours or Hydra's) to DB as a prior map, "
      "one revision; creates DB if missing");
  command->add_option("DB", args->db, "database file")->required();
  command->add_option("FILE", args->file, "the graph file")->required();
  command->add_option("--format", args->format, "the file's format")
      ->check(CLI::IsMember({"spark_dsg"}))
      ->capture_default_str();
  args->wait.add_to(*command);
  command->callback(
      [args, &exit_status] { exit_status = guarded([&] { return run_import(*args); }); });
}

}  // namespace lost3dsg::cli
