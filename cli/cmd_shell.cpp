// lost3dsg shell DB: interactive queries. On a terminal: GNU readline (editing, history in
// ~/.lost3dsg_history, tab completion); from a pipe or file: plain lines, no prompts, exit status 1
// if any line failed. The database is opened read-only: the shell never writes, and it keeps
// answering while another process ingests (WAL).
#include <readline/history.h>
#include <readline/readline.h>
#include <unistd.h>

#include <cstdlib>
#include <iostream>
#include <sstream>

#include "cli/commands.h"
#include "cli/images.h"
#include "cli/options.h"
#include "engine/store/store.h"
#include "query/phrase_scorer.h"
#include "query/shell.h"

namespace lost3dsg::cli {

namespace {

struct ShellArgs {
  std::string db;
  std::string scorer = "auto";
  bool json = false;
  std::optional<double> now;
  ProfileOptions profile;
  SqlBounds sql;
};

//! Longest input line read from a pipe; the rest of a longer line is skipped (and refused).
constexpr std::size_t kMaxLineBytes = 64 * 1024;

//! Reads one line of at most kMaxLineBytes; false at the end of input. `truncated` is set when
//! the line was longer (its tail is discarded).
bool read_line(std::istream& in, std::string& line, bool& truncated) {
  line.clear();
  truncated = false;
  int c;
  bool any = false;
  while ((c = in.get()) != std::char_traits<char>::eof()) {
    any = true;
    if (c == '\n') return true;
    if (line.size() < kMaxLineBytes) {
      line += static_cast<char>(c);
    } else {
      truncated = true;
    }
  }
  return any;
}

int run_piped(query::Shell& shell) {
  bool failed = false;
  std::string line;
  bool truncated = false;
  while (read_line(std::cin, line, truncated)) {
    if (truncated) {
      std::cerr << "error: input line longer than " << kMaxLineBytes << " bytes refused\n";
      failed = true;
      continue;
    }
    const query::Shell::Outcome outcome = shell.handle(line, std::cout, std::cerr);
    std::cout.flush();
    failed = failed || !outcome.ok;
    if (outcome.quit) break;
  }
  return failed ? 1 : 0;
}

query::Shell* completing_shell = nullptr;

char* complete_word(const char* text, int state) {
  static std::vector<std::string> matches;
  static std::size_t next = 0;
  if (state == 0) {
    matches = completing_shell->completions(text);
    next = 0;
  }
  if (next >= matches.size()) return nullptr;
  return strdup(matches[next++].c_str());
}

char** complete(const char* text, int, int) {
  rl_attempted_completion_over = 1;
  return rl_completion_matches(text, complete_word);
}

int run_interactive(query::Shell& shell, Store& store, const std::string& db) {
  std::cout << "lost3dsg shell on " << db << " (head revision " << store.head_revision()
            << "); .help for help, .quit to leave\n";
  rl_readline_name = "lost3dsg";
  completing_shell = &shell;
  rl_attempted_completion_function = complete;
  const char* home = std::getenv("HOME");
  const std::string history_file =
      home != nullptr && *home != '\0' ? std::string(home) + "/.lost3dsg_history" : "";
  if (!history_file.empty()) read_history(history_file.c_str());
  stifle_history(1000);
  for (;;) {
    char* raw = readline(shell.prompt().c_str());
    if (raw == nullptr) {
      std::cout << "\n";
      break;
    }
    const std::string line = raw;
    std::free(raw);
    if (line.find_first_not_of(" \t") != std::string::npos) add_history(line.c_str());
    if (shell.handle(line, std::cout, std::cerr).quit) break;
    std::cout.flush();
  }
  if (!history_file.empty()) write_history(history_file.c_str());
  completing_shell = nullptr;
  return 0;
}

}  // namespace

void add_shell_command(CLI::App& app, int& exit_status) {
  auto args = std::make_shared<ShellArgs>();
  CLI::App* command = app.add_subcommand(
      "shell", "Interactive queries, history and audit on a database (read-only)");
  command->add_option("DB", args->db, "database file")->required();
  command->add_flag("--json", args->json, "start in .mode json");
  command->add_option("--now", args->now,
                      "Unix seconds that \"5 minutes ago\" counts from (default: the clock)");
  command->add_option("--scorer", args->scorer, "how phrases are matched")
      ->check(CLI::IsMember(query::scorer_names()))
      ->capture_default_str();
  args->profile.add_to(*command);
  command
      ->add_option("--sql-seconds", args->sql.seconds,
                   "longest a .sql statement may run before it is stopped")
      ->check(CLI::Range(0.001, 1e6))
      ->capture_default_str();
  command
      ->add_option("--sql-max-bytes", args->sql.max_value_bytes,
                   "longest string or blob a .sql statement may make")
      ->check(CLI::Range(std::int64_t{1}, std::int64_t{1'000'000'000}))
      ->capture_default_str();
  command->add_option("--sql-max-rows", args->sql.max_rows, "most rows .sql reads of one answer")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  command->callback([args, &exit_status] {
    exit_status = guarded([&] {
      std::string fallback;
      const std::unique_ptr<query::PhraseScorer> scorer =
          query::make_scorer(args->scorer, &fallback, args->profile.load());
      if (!fallback.empty())
        std::cerr << "lost3dsg: note: matching words lexically, the similarity models are not "
                     "installed ("
                  << fallback << ")\n";
      Store store = Store::open(args->db, OpenMode::kReadOnly);
      store.map_into_memory();  // a session of many questions
      query::QueryOptions options;
      options.now = args->now;
      query::Shell shell(store, *scorer, options, args->sql, map_writer());
      if (args->json) {
        std::ostringstream ignored;
        shell.handle(".mode json", ignored, std::cerr);
      }
      return isatty(STDIN_FILENO) ? run_interactive(shell, store, args->db) : run_piped(shell);
    });
  });
}

}  // namespace lost3dsg::cli
