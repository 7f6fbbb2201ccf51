#include "query/shell.h"

#include <type_traits>
#include <variant>

#include "engine/base/text.h"
#include "engine/draw/scene_drawing.h"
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
    "  .draw FILE            draw the scene queries answer for: FILE.png a map, FILE.dot the\n"
    "                        graph (.svg, .pdf through Graphviz's dot)\n"
    "  .quit                 leave (also .exit, or end of input)\n"
    "Queries (docs/query-language.md has the grammar):\n";

constexpr std::string_view kDotCommands[] = {".help",   ".mode",    ".revision", ".at",   ".sql",
                                             ".schema", ".explain", ".draw",     ".quit", ".exit"};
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

// ---- .sql

json cell_json(const SqlValue& cell) {
  return std::visit(
      [](const auto& value) -> json {
        using Value = std::decay_t<decltype(value)>;
        if constexpr (std::is_same_v<Value, std::monostate>) {
          return nullptr;
        } else if constexpr (std::is_same_v<Value, BlobSize>) {
          return "<blob " + std::to_string(value.bytes) + " bytes>";
        } else {
          return value;
        }
      },
      cell);
}

std::string cell_text(const SqlValue& cell) {
  const json value = cell_json(cell);
  if (value.is_null()) return "NULL";
  if (value.is_string()) return value.get<std::string>();
  return value.dump();
}

}  // namespace

Shell::Shell(Store& store, const PhraseScorer& scorer, QueryOptions options, SqlBounds sql_bounds,
             MapWriter map_writer)
    : store_(store),
      engine_(store, scorer),
      options_(std::move(options)),
      sql_bounds_(sql_bounds),
      map_writer_(std::move(map_writer)) {}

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
    err << "error: " << text::printable(error.what(), /*keep_newlines=*/true) << "\n";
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
    const std::vector<std::string> statements = store_.schema_sql(
        argument.empty() ? std::nullopt : std::optional<std::string_view>(argument));
    if (statements.empty())
      throw std::runtime_error("no table or index named '" + std::string(argument) + "'");
    for (const std::string& statement : statements) out << statement << ";\n";
  } else if (command == ".draw") {
    if (argument.empty())
      throw std::runtime_error(".draw takes a file: .draw map.png, or .draw graph.dot");
    DrawOptions options;
    options.revision = pinned_.value_or(store_.head_revision());
    write_picture(store_, options, std::string(argument), map_writer_);
    out << "drew revision " << options.revision << " to " << argument << "\n";
  } else if (command == ".explain") {
    QueryOptions options = options_;
    if (pinned_) options.at = TimeRef{TimeRef::Kind::kRevision, *pinned_, 0, {}, {}};
    out << engine_.explain(argument, options);
  } else {
    throw std::runtime_error("unknown command '" + std::string(command) + "' (try .help)");
  }
}

void Shell::run_sql(std::string_view sql, std::ostream& out) {
  const SqlAnswer answer = store_.run_read_only_sql(sql, ".sql", sql_bounds_);
  if (mode_ == OutputMode::kJson) {
    json array = json::array();
    for (const std::vector<SqlValue>& cells : answer.rows) {
      json row = json::object();
      for (std::size_t i = 0; i < cells.size(); ++i) row[answer.columns[i]] = cell_json(cells[i]);
      array.push_back(std::move(row));
    }
    out << array.dump() << "\n";
    return;
  }
  std::vector<std::vector<std::string>> rows;
  for (const std::vector<SqlValue>& cells : answer.rows) {
    std::vector<std::string>& row = rows.emplace_back();
    for (const SqlValue& cell : cells) row.push_back(cell_text(cell));
  }
  out << render_table(answer.columns, rows);
  if (answer.truncated) {
    out << "(the first " << rows.size() << " rows; more were not read: --sql-max-rows)\n";
  } else {
    out << "(" << rows.size() << (rows.size() == 1 ? " row)\n" : " rows)\n");
  }
}

}  // namespace lost3dsg::query
