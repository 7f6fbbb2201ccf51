// Store::run_read_only_sql(): read-only by construction, whatever the connection allows.
#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <initializer_list>
#include <memory>
#include <stdexcept>

#include "engine/base/text.h"
#include "engine/store/store.h"

namespace lost3dsg {

namespace {

bool one_of(std::string_view word, std::initializer_list<std::string_view> words) {
  return std::find(words.begin(), words.end(), word) != words.end();
}

//! Pragmas that only report. Those in the first list take a table or index name argument;
//! any other argument would set a value and is refused.
bool pragma_allowed(std::string_view name, const char* argument) {
  const std::string pragma = text::ascii_lower(name);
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
      return second != nullptr &&
                     one_of(text::ascii_lower(second),
                            {"load_extension", "fts3_tokenizer", "readfile", "writefile", "edit"})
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
RawStatement prepare_read_only(sqlite3* db, std::string_view sql, std::string_view origin) {
  const std::string name(origin);
  const std::string_view body = text::trim(sql);
  std::size_t word_end = 0;
  while (word_end < body.size() && std::isalpha(static_cast<unsigned char>(body[word_end])))
    ++word_end;
  if (!one_of(text::ascii_lower(body.substr(0, word_end)),
              {"select", "with", "values", "explain", "pragma"}))
    throw std::runtime_error(name +
                             " is read-only: a statement must start with SELECT, WITH, VALUES, "
                             "EXPLAIN or PRAGMA");
  sqlite3_set_authorizer(db, authorise, nullptr);
  sqlite3_stmt* raw = nullptr;
  const char* tail = nullptr;
  const int rc = sqlite3_prepare_v2(db, body.data(), static_cast<int>(body.size()), &raw, &tail);
  sqlite3_set_authorizer(db, nullptr, nullptr);
  RawStatement stmt(raw);
  if (rc != SQLITE_OK) {
    throw std::runtime_error(rc == SQLITE_AUTH ? name + " is read-only: " + sqlite3_errmsg(db)
                                               : std::string(sqlite3_errmsg(db)));
  }
  if (!stmt) throw std::runtime_error(name + ": no statement");
  const std::string_view rest =
      text::trim(std::string_view(tail, body.data() + body.size() - tail));
  if (!rest.empty() && rest != ";")
    throw std::runtime_error(name + " runs one statement at a time");
  if (!sqlite3_stmt_readonly(stmt.get()))
    throw std::runtime_error(name + " is read-only: this statement would write");
  return stmt;
}

SqlValue cell(sqlite3_stmt* stmt, int column) {
  switch (sqlite3_column_type(stmt, column)) {
    case SQLITE_INTEGER:
      return std::int64_t{sqlite3_column_int64(stmt, column)};
    case SQLITE_FLOAT:
      return sqlite3_column_double(stmt, column);
    case SQLITE_NULL:
      return std::monostate{};
    case SQLITE_BLOB:
      return BlobSize{static_cast<std::size_t>(sqlite3_column_bytes(stmt, column))};
    default:
      return std::string(reinterpret_cast<const char*>(sqlite3_column_text(stmt, column)),
                         static_cast<std::size_t>(sqlite3_column_bytes(stmt, column)));
  }
}

// The bounds of one statement on the connection while it runs: SQLite's progress handler stops it
// at the deadline (checked every 1,000 virtual machine steps), SQLITE_LIMIT_LENGTH refuses longer
// values; both are restored after, whatever happens.
class BoundedRun {
 public:
  BoundedRun(sqlite3* db, const SqlBounds& bounds)
      : db_(db),
        deadline_(std::chrono::steady_clock::now() +
                  std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                      std::chrono::duration<double>(std::clamp(bounds.seconds, 0.0, 1e6)))),
        length_(sqlite3_limit(
            db, SQLITE_LIMIT_LENGTH,
            static_cast<int>(std::clamp<std::int64_t>(bounds.max_value_bytes, 1, 1'000'000'000)))) {
    sqlite3_progress_handler(db, 1000, past_deadline, &deadline_);
  }
  ~BoundedRun() {
    sqlite3_progress_handler(db_, 0, nullptr, nullptr);
    sqlite3_limit(db_, SQLITE_LIMIT_LENGTH, length_);
  }
  BoundedRun(const BoundedRun&) = delete;
  BoundedRun& operator=(const BoundedRun&) = delete;

 private:
  static int past_deadline(void* deadline) {
    return std::chrono::steady_clock::now() >
           *static_cast<std::chrono::steady_clock::time_point*>(deadline);
  }
  sqlite3* db_;
  std::chrono::steady_clock::time_point deadline_;
  int length_;
};

}  // namespace

SqlAnswer Store::run_read_only_sql(std::string_view sql, std::string_view origin,
                                   const SqlBounds& bounds) {
  const BoundedRun bounded(db_.handle(), bounds);
  RawStatement stmt = prepare_read_only(db_.handle(), sql, origin);
  SqlAnswer answer;
  const int columns = sqlite3_column_count(stmt.get());
  for (int i = 0; i < columns; ++i) answer.columns.emplace_back(sqlite3_column_name(stmt.get(), i));
  int rc;
  while ((rc = sqlite3_step(stmt.get())) == SQLITE_ROW) {
    if (answer.rows.size() == bounds.max_rows) {
      answer.truncated = true;
      return answer;
    }
    std::vector<SqlValue>& row = answer.rows.emplace_back();
    for (int i = 0; i < columns; ++i) row.push_back(cell(stmt.get(), i));
  }
  if (rc == SQLITE_INTERRUPT) {
    char seconds[32];
    std::snprintf(seconds, sizeof seconds, "%g", bounds.seconds);
    throw std::runtime_error(std::string(origin) + ": stopped after " + seconds +
                             " s (the time one statement may take)");
  }
  if (rc == SQLITE_TOOBIG) {
    throw std::runtime_error(std::string(origin) + ": a value longer than " +
                             std::to_string(bounds.max_value_bytes) +
                             " bytes (the longest one statement may make)");
  }
  if (rc != SQLITE_DONE) throw std::runtime_error(sqlite3_errmsg(db_.handle()));
  return answer;
}

}  // namespace lost3dsg
