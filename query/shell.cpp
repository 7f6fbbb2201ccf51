#include "query/shell.h"

#include <algorithm>
#include <cctype>
#include <memory>

#include "query/format.h"
#include "query/parser.h"
#include "query/planner.h"

namespace lost3dsg::query {

namespace {

using nlohmann::json;

constexpr std::string_view kHelp =
    "Type a query, or a command:\n"
    "  .help                 this text\n"
    "  .mode table|json      how answers are printed (now: %MODE%)\n"
    "  .revision             the head revision, and the one queries answer for\n"
    "  .at REV               answer for revision REV (also: seq N, 2026-12-13T10:00:00Z,\n"
    "                        5 minutes ago); .at head answers for the latest again\n"
    "  .sql SELECT ...       one read-only SQL statement on the database\n"
    "  .schema [TABLE]       the database schema\n"
    "  .explain QUERY        how a query is read and planned, without running it\n"
    "  .quit                 leave (also .exit, or end of input)\n"
    "Queries (docs/query-language.md has the grammar):\n";

constexpr std::string_view kDotCommands[] = {".help",   ".mode",    ".revision", ".at",  ".sql",
                                             ".schema", ".explain", ".quit",     ".exit"};
constexpr std::string_view kKeywords[] = {
    "where",   "what",      "find",       "list",    "how",     "many",     "history",
    "changes", "changed",   "why",        "since",   "between", "revision", "seq",
    "time",    "head",      "minutes",    "hours",   "seconds", "ago",      "within",
    "near",    "under",     "above",      "inside",  "objects", "surfaces", "rooms",
    "things",  "uncertain", "persistent", "removed", "moved",   "there",    "with"};

std::string_view trim(std::string_view text) {
  const auto space = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; };
  while (!text.empty() && space(text.front())) text.remove_prefix(1);
  while (!text.empty() && space(text.back())) text.remove_suffix(1);
  return text;
}

std::string lower(std::string_view text) {
  std::string out(text);
  for (char& c : out)
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  return out;
}

// ---- .sql: read-only by construction ----

bool one_of(std::string_view word, std::initializer_list<std::string_view> words) {
  return std::find(words.begin(), words.end(), word) != words.end();
}

//! Pragmas that only report. Those in the second list take a table or index name argument;
//! any other argument would set a value and is refused.
bool pragma_allowed(std::string_view name, const char* argument) {
  const std::string pragma = lower(name);
  if (one_of(pragma, {"table_info", "table_xinfo", "index_list", "index_info", "index_xinfo",
                      "foreign_key_list"}))
    return true;
  return argument == nullptr &&
         one_of(pragma, {"user_version",      "schema_version", "application_id",  "page_count",
                         "page_size",         "freelist_count", "journal_mode",    "encoding",
                         "database_list",     "table_list",     "compile_options", "function_list",
                         "module_list",       "pragma_list",    "collation_list",  "data_version",
                         "foreign_key_check", "quick_check",    "integrity_check", "query_only"});
}

int authorise(void*, int action, const char* first, const char* second, const char*, const char*) {
  switch (action) {
    case SQLITE_SELECT:
    case SQLITE_READ:
    case SQLITE_RECURSIVE:
      return SQLITE_OK;
    case SQLITE_FUNCTION:
      return second != nullptr && one_of(lower(second), {"load_extension", "fts3_tokenizer",
                                                         "readfile", "writefile", "edit"})
                 ? SQLITE_DENY
                 : SQLITE_OK;
    case SQLITE_PRAGMA:
      return first != nullptr && pragma_allowed(first, second) ? SQLITE_OK : SQLITE_DENY;
    default:
      return SQLITE_DENY;
  }
}

struct StatementDeleter {
  void operator()(sqlite3_stmt* stmt) const { sqlite3_finalize(stmt); }
};
using RawStatement = std::unique_ptr<sqlite3_stmt, StatementDeleter>;

//! Prepares `sql` under the authoriser; throws std::runtime_error saying why it is refused.
RawStatement prepare_read_only(sqlite3* db, std::string_view sql) {
  const std::string_view body = trim(sql);
  std::size_t word_end = 0;
  while (word_end < body.size() && std::isalpha(static_cast<unsigned char>(body[word_end])))
    ++word_end;
  if (!one_of(lower(body.substr(0, word_end)), {"select", "with", "values", "explain", "pragma"}))
    throw std::runtime_error(
        ".sql is read-only: a statement must start with SELECT, WITH, VALUES, EXPLAIN or PRAGMA");
  sqlite3_set_authorizer(db, authorise, nullptr);
  sqlite3_stmt* raw = nullptr;
  const char* tail = nullptr;
  const int rc = sqlite3_prepare_v2(db, body.data(), static_cast<int>(body.size()), &raw, &tail);
  sqlite3_set_authorizer(db, nullptr, nullptr);
  RawStatement stmt(raw);
  if (rc != SQLITE_OK) {
    throw std::runtime_error(rc == SQLITE_AUTH
                                 ? std::string(".sql is read-only: ") + sqlite3_errmsg(db)
                                 : std::string(sqlite3_errmsg(db)));
  }
  if (!stmt) throw std::runtime_error(".sql: no statement");
  const std::string_view rest = trim(std::string_view(tail, body.data() + body.size() - tail));
  if (!rest.empty() && rest != ";") throw std::runtime_error(".sql runs one statement at a time");
  if (!sqlite3_stmt_readonly(stmt.get()))
    throw std::runtime_error(".sql is read-only: this statement would write");
  return stmt;
}

json cell_json(sqlite3_stmt* stmt, int column) {
  switch (sqlite3_column_type(stmt, column)) {
    case SQLITE_INTEGER:
      return sqlite3_column_int64(stmt, column);
    case SQLITE_FLOAT:
      return sqlite3_column_double(stmt, column);
    case SQLITE_NULL:
      return nullptr;
    case SQLITE_BLOB:
      return "<blob " + std::to_string(sqlite3_column_bytes(stmt, column)) + " bytes>";
    default:
      return std::string(reinterpret_cast<const char*>(sqlite3_column_text(stmt, column)),
                         static_cast<std::size_t>(sqlite3_column_bytes(stmt, column)));
  }
}

std::string cell_text(sqlite3_stmt* stmt, int column) {
  const json cell = cell_json(stmt, column);
  if (cell.is_null()) return "NULL";
  if (cell.is_string()) return cell.get<std::string>();
  return cell.dump();
}

}  // namespace

Shell::Shell(Store& store, const PhraseScorer& scorer, QueryOptions options)
    : store_(store), engine_(store, scorer), options_(std::move(options)) {}

std::string Shell::prompt() const {
  return pinned_ ? "lost3dsg@" + std::to_string(*pinned_) + "> " : "lost3dsg> ";
}

std::vector<std::string> Shell::completions(std::string_view prefix) const {
  std::vector<std::string> out;
  const std::string wanted = lower(prefix);
  for (std::string_view command : kDotCommands)
    if (command.substr(0, wanted.size()) == wanted) out.emplace_back(command);
  for (std::string_view keyword : kKeywords)
    if (keyword.substr(0, wanted.size()) == wanted) out.emplace_back(keyword);
  return out;
}

Shell::Outcome Shell::handle(std::string_view line, std::ostream& out, std::ostream& err) {
  const std::string_view text = trim(line);
  if (text.empty() || text.substr(0, 2) == "--" || text.front() == '#') return {};
  try {
    if (text.front() == '.') {
      const std::size_t space = text.find_first_of(" \t");
      const std::string command = lower(text.substr(0, space));
      const std::string_view argument =
          space == std::string_view::npos ? std::string_view() : trim(text.substr(space));
      if (command == ".quit" || command == ".exit") return {true, true};
      run_dot(command, argument, out);
    } else {
      run_query(text, out);
    }
    return {};
  } catch (const QueryError& error) {
    err << format_error(text, error);
  } catch (const std::exception& error) {
    err << "error: " << error.what() << "\n";
  }
  return {false, false};
}

void Shell::run_query(std::string_view text, std::ostream& out) {
  QueryOptions options = options_;
  if (pinned_) options.at = TimeRef{TimeRef::Kind::kRevision, *pinned_, 0, {}, {}};
  const Answer answer = engine_.ask(text, options);
  if (mode_ == OutputMode::kJson) {
    out << to_json(answer).dump() << "\n";
  } else {
    out << to_table(answer);
  }
}

void Shell::run_dot(std::string_view command, std::string_view argument, std::ostream& out) {
  if (command == ".help") {
    std::string help(kHelp);
    help.replace(help.find("%MODE%"), 6, mode_ == OutputMode::kJson ? "json" : "table");
    out << help;
    for (std::string_view example : example_queries()) out << "  " << example << "\n";
  } else if (command == ".mode") {
    const std::string mode = lower(argument);
    if (mode == "table") {
      mode_ = OutputMode::kTable;
    } else if (mode == "json") {
      mode_ = OutputMode::kJson;
    } else if (!mode.empty()) {
      throw std::runtime_error(".mode takes table or json, not '" + std::string(argument) + "'");
    }
    out << "mode " << (mode_ == OutputMode::kJson ? "json" : "table") << "\n";
  } else if (command == ".revision") {
    const std::int64_t head = store_.head_revision();
    out << "head revision " << head << "\n";
    out << "answering for revision " << pinned_.value_or(head)
        << (pinned_ ? " (.at; .at head to follow the head)" : " (the head)") << "\n";
  } else if (command == ".at") {
    const TimeRef time = parse_time_reference(argument.empty() ? "head" : argument);
    if (time.kind == TimeRef::Kind::kHead) {
      pinned_.reset();
      out << "answering for the head revision (" << store_.head_revision() << ")\n";
    } else {
      pinned_ = resolve_time(time, store_, options_.now);
      out << "answering for revision " << *pinned_ << "\n";
    }
  } else if (command == ".sql") {
    run_sql(argument, out);
  } else if (command == ".schema") {
    auto stmt = store_.db().prepare(
        "SELECT sql FROM sqlite_master WHERE sql IS NOT NULL AND (?1 IS NULL OR name = ?1 OR "
        "tbl_name = ?1) ORDER BY tbl_name, type DESC, name");
    if (argument.empty()) {
      stmt.bind_null(1);
    } else {
      stmt.bind(1, argument);
    }
    bool any = false;
    while (stmt.step()) {
      out << stmt.column_text(0) << ";\n";
      any = true;
    }
    if (!any) throw std::runtime_error("no table or index named '" + std::string(argument) + "'");
  } else if (command == ".explain") {
    QueryOptions options = options_;
    if (pinned_) options.at = TimeRef{TimeRef::Kind::kRevision, *pinned_, 0, {}, {}};
    out << engine_.explain(argument, options);
  } else {
    throw std::runtime_error("unknown command '" + std::string(command) + "' (try .help)");
  }
}

void Shell::run_sql(std::string_view sql, std::ostream& out) {
  RawStatement stmt = prepare_read_only(store_.db().handle(), sql);
  const int columns = sqlite3_column_count(stmt.get());
  std::vector<std::string> header;
  for (int i = 0; i < columns; ++i) header.emplace_back(sqlite3_column_name(stmt.get(), i));
  std::vector<std::vector<std::string>> rows;
  json array = json::array();
  int rc;
  while ((rc = sqlite3_step(stmt.get())) == SQLITE_ROW) {
    if (mode_ == OutputMode::kJson) {
      json row = json::object();
      for (int i = 0; i < columns; ++i)
        row[header[static_cast<std::size_t>(i)]] = cell_json(stmt.get(), i);
      array.push_back(std::move(row));
    } else {
      std::vector<std::string> row;
      for (int i = 0; i < columns; ++i) row.push_back(cell_text(stmt.get(), i));
      rows.push_back(std::move(row));
    }
  }
  if (rc != SQLITE_DONE) throw std::runtime_error(sqlite3_errmsg(store_.db().handle()));
  if (mode_ == OutputMode::kJson) {
    out << array.dump() << "\n";
    return;
  }
  out << render_table(header, rows);
  out << "(" << rows.size() << (rows.size() == 1 ? " row)\n" : " rows)\n");
}

}  // namespace lost3dsg::query
