// lost3dsg history DB "PHRASE" [--json]: shortcut for `lost3dsg query DB "history of PHRASE"`.
#include <iostream>

#include "cli/commands.h"
#include "cli/options.h"
#include "query/command.h"
#include "query/phrase_scorer.h"

namespace lost3dsg::cli {

namespace {

struct HistoryArgs {
  std::string db;
  std::string phrase;
  query::CommandOptions options;
  ProfileOptions profile;
};

}  // namespace

void add_history_command(CLI::App& app, int& exit_status) {
  auto args = std::make_shared<HistoryArgs>();
  CLI::App* command = app.add_subcommand(
      "history", "Every version of the nodes a phrase names: where, when and why");
  command->add_option("DB", args->db, "database file")->required();
  command->add_option("PHRASE", args->phrase, "what to trace, e.g. \"the red hammer\"")->required();
  command->add_flag("--json", args->options.json, "print the answer as JSON");
  command->add_flag("--pretty", args->options.pretty, "print the answer as indented JSON");
  auto* seq = command->add_option("--at-seq", args->options.at_seq,
                                  "history up to the frame with this seq");
  auto* rev = command->add_option("--at-revision", args->options.at_revision,
                                  "history up to this revision");
  seq->excludes(rev);
  command->add_option("--scorer", args->options.scorer, "how phrases are matched")
      ->check(CLI::IsMember(query::scorer_names()))
      ->capture_default_str();
  args->profile.add_to(*command);
  command->callback([args, &exit_status] {
    exit_status = guarded([&] {
      args->options.config = args->profile.load();
      return query::run_command(args->db, "history of " + args->phrase, args->options, std::cout,
                                std::cerr);
    });
  });
}

}  // namespace lost3dsg::cli
