// lost3dsg check DB [--json]: SQLite's checks of the file and the store's invariants
// (engine/store/integrity.h). Exit status 0: sound; 1: a problem found (each printed).
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "engine/base/text.h"
#include "engine/store/integrity.h"
#include "engine/store/store.h"

namespace lost3dsg::cli {

void add_check_command(CLI::App& app, int& exit_status) {
  auto db = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  CLI::App* command = app.add_subcommand(
      "check", "Check a database: every page and index, references, and the history's invariants");
  command->add_option("DB", *db, "database file")->required();
  command->add_flag("--json", *json, "the problems as JSON");
  command->callback([db, json, &exit_status] {
    exit_status = guarded([&] {
      Store store = Store::open(*db, OpenMode::kReadOnly);
      const std::vector<IntegrityProblem> problems = check_integrity(store);
      if (*json) {
        nlohmann::json out = {{"ok", problems.empty()}, {"problems", nlohmann::json::array()}};
        for (const IntegrityProblem& problem : problems)
          out["problems"].push_back({{"check", problem.check}, {"detail", problem.detail}});
        std::cout << out.dump(2) << "\n";
      } else if (problems.empty()) {
        std::cout << *db << ": ok (integrity_check, foreign keys, revisions, versions, events)\n";
      } else {
        for (const IntegrityProblem& problem : problems)
          std::cout << *db << ": " << problem.check << ": " << text::printable(problem.detail)
                    << "\n";
      }
      return problems.empty() ? 0 : 1;
    });
  });
}

}  // namespace lost3dsg::cli
