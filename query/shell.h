// query/shell.h: the interactive session behind `lost3dsg shell DB`, one input line at a time:
// queries and dot commands (.help, .mode, .revision, .at, .sql, .schema, .explain, .draw, .quit).
// Terminal handling (readline, prompts) is the caller's (cli/cmd_shell.cpp); this class only
// turns a line into output, so that it can be tested with strings.
// Contract: nothing a line can say modifies the database. The Store must be opened with
// OpenMode::kReadOnly (read-only connection + PRAGMA query_only); on top of that, `.sql` runs
// through Store::run_read_only_sql, which refuses whatever could write. `.draw FILE` writes the
// picture it names (engine/draw/scene_drawing.h) and nothing else.
// Thread safety: one thread, like the Store.
#pragma once

#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "engine/draw/scene_drawing.h"
#include "engine/store/store.h"
#include "query/executor.h"
#include "query/phrase_scorer.h"

namespace lost3dsg::query {

enum class OutputMode { kTable, kJson };

class Shell {
 public:
  //! `store` and `scorer` must outlive the shell. `sql_bounds`: what one `.sql` statement may
  //! cost. `map_writer`: how `.draw FILE.png` writes its map.
  Shell(Store& store, const PhraseScorer& scorer, QueryOptions options = {},
        SqlBounds sql_bounds = {}, MapWriter map_writer = write_map);

  struct Outcome {
    bool ok = true;     //!< false: the line was refused or failed (the error went to `err`)
    bool quit = false;  //!< .quit / .exit
  };
  //! Runs one line. Results go to `out`, errors (with a caret for queries) to `err`.
  Outcome handle(std::string_view line, std::ostream& out, std::ostream& err);

  //! "lost3dsg> ", or "lost3dsg@12> " while `.at 12` pins the revision.
  std::string prompt() const;
  //! Dot commands and query words starting with `prefix` (tab completion of one word).
  std::vector<std::string> completions(std::string_view prefix) const;

  OutputMode mode() const { return mode_; }

 private:
  void run_query(std::string_view text, std::ostream& out);
  void run_dot(std::string_view command, std::string_view argument, std::ostream& out);
  void run_sql(std::string_view sql, std::ostream& out);

  Store& store_;
  QueryEngine engine_;
  QueryOptions options_;
  OutputMode mode_ = OutputMode::kTable;
  std::optional<std::int64_t> pinned_;  //!< .at: the revision queries answer for
  SqlBounds sql_bounds_;
  MapWriter map_writer_;
};

}  // namespace lost3dsg::query
