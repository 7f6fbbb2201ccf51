// lost3dsg query DB "TEXT" [--json] [--at-seq N | --at-revision R]: one query, answered.
#include <iostream>

#include "cli/commands.h"
#include "cli/options.h"
#include "query/command.h"
#include "query/phrase_scorer.h"

namespace lost3dsg::cli {

namespace {

struct QueryArgs {
  std::string db;
  std::string text;
  query::CommandOptions options;
  ProfileOptions profile;
};

}  // namespace

void add_query_command(CLI::App& app, int& exit_status) {
  auto args = std::make_shared<QueryArgs>();
  CLI::App* command = app.add_subcommand(
      "query", "Answer one query, e.g. \"where is the red hammer\" (docs/query-language.md)");
  command->add_option("DB", args->db, "database file")->required();
  command->add_option("TEXT", args->text, "the query")->required();
  command->add_flag("--json", args->options.json, "print the answer as JSON");
  command->add_flag("--pretty", args->options.pretty, "print the answer as indented JSON");
  command->add_flag("--explain", args->options.explain,
                    "print how the query is read and planned instead of answering it");
  auto* seq = command->add_option("--at-seq", args->options.at_seq,
                                  "answer for the scene right after the frame with this seq");
  auto* rev = command->add_option("--at-revision", args->options.at_revision,
                                  "answer for the scene right after this revision");
  seq->excludes(rev);
  command->add_option("--now", args->options.now,
                      "Unix seconds that \"5 minutes ago\" counts from (default: the clock)");
  command
      ->add_option("--limit", args->options.limit,
                   "most results of a ranked query, most nodes of a history or why "
                   "(default 10 and 3)")
      ->check(CLI::Validator(
          [](const std::string& value) {
            return value.find_first_not_of("0123456789") == std::string::npos && !value.empty() &&
                           value.find_first_not_of('0') != std::string::npos
                       ? std::string()
                       : "a whole number of at least 1, not '" + value + "'";
          },
          "N >= 1"));
  command->add_option("--scorer", args->options.scorer, "how phrases are matched")
      ->check(CLI::IsMember(query::scorer_names()))
      ->capture_default_str();
  args->profile.add_to(*command);
  command->callback([args, &exit_status] {
    exit_status = guarded([&] {
      args->options.config = args->profile.load();
      return query::run_command(args->db, args->text, args->options, std::cout, std::cerr);
    });
  });
}

}  // namespace lost3dsg::cli
