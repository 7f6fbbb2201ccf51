#include "engine/store/sqlite.h"

#include <functional>
#include <string>
#include <unordered_map>
#include <utility>

namespace lost3dsg {

//! Idle statements of Database::prepare_cached(), at most one per SQL text.
class StatementCache {
 public:
  StatementCache() = default;
  StatementCache(const StatementCache&) = delete;
  StatementCache& operator=(const StatementCache&) = delete;
  ~StatementCache() {
    for (auto& [sql, stmt] : idle_) sqlite3_finalize(stmt);
  }

  //! The idle statement of `sql`, now in use, or null.
  sqlite3_stmt* take(std::string_view sql) {
    auto it = idle_.find(sql);
    if (it == idle_.end()) return nullptr;
    sqlite3_stmt* stmt = it->second;
    idle_.erase(it);
    return stmt;
  }

  //! Keeps `stmt` (reset, bindings cleared) unless its text has an idle statement already.
  void give_back(sqlite3_stmt* stmt) {
    sqlite3_reset(stmt);
    sqlite3_clear_bindings(stmt);
    if (!idle_.emplace(sqlite3_sql(stmt), stmt).second) sqlite3_finalize(stmt);
  }

 private:
  struct Hash {
    using is_transparent = void;
    std::size_t operator()(std::string_view text) const {
      return std::hash<std::string_view>{}(text);
    }
  };
  std::unordered_map<std::string, sqlite3_stmt*, Hash, std::equal_to<>> idle_;
};

namespace {

// How long every connection waits for another's lock before it fails with SQLITE_BUSY.
constexpr int kBusyTimeoutMs = 5000;

// What a failure of the file or its surroundings means, in words: a person told "attempt to write
// a readonly database" after a statement's SQL does not learn that the folder is read-only.
// Empty: the statement's own failure (a constraint, a type), where its SQL helps.
std::string environment_fault(int rc) {
  switch (rc & 0xff) {
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
      return "another program holds a lock on the database (waited " +
             std::to_string(kBusyTimeoutMs / 1000) + " s)";
    case SQLITE_READONLY:
    case SQLITE_PERM:
      return "the database or its folder is read-only";
    case SQLITE_CANTOPEN:
      return "a file of the database (its -wal or -shm beside it) cannot be opened: is the folder "
             "writable?";
    case SQLITE_FULL:
      return "the disk is full";
    case SQLITE_IOERR:
      return "an I/O error on the database file";
    case SQLITE_CORRUPT:
    case SQLITE_NOTADB:
      return "the database file is damaged (lost3dsg check DB tells more)";
    default:
      return {};
  }
}

// The error of `rc`: an environment fault in words, then SQLite's message; else SQLite's message
// after `context` (the statement, when it helps).
[[noreturn]] void fail_with(int rc, const std::string& sqlite_message, std::string_view context) {
  if (const std::string words = environment_fault(rc); !words.empty()) {
    throw SqliteError(words + " (SQLite: " + sqlite_message + ")", rc);
  }
  throw SqliteError(context.empty() ? sqlite_message : std::string(context) + ": " + sqlite_message,
                    rc);
}

[[noreturn]] void fail(sqlite3* db, int rc, std::string_view context) {
  fail_with(rc, db ? sqlite3_errmsg(db) : sqlite3_errstr(rc), context);
}

//! "file:" URI of `path` with `query`: '%', '?' and '#', which end or escape a URI's path, and
//! every byte outside printable ASCII percent-encoded (SQLite's URI rules).
std::string file_uri(const std::filesystem::path& path, std::string_view query) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  std::string uri = "file:";
  for (const unsigned char c : path.string()) {
    if (c <= ' ' || c >= 0x7f || c == '%' || c == '?' || c == '#') {
      uri += '%';
      uri += kHex[c >> 4];
      uri += kHex[c & 0xf];
    } else {
      uri += static_cast<char>(c);
    }
  }
  return uri + "?" + std::string(query);
}

}  // namespace

Database Database::open(const std::filesystem::path& path, Mode mode) {
  int flags = SQLITE_OPEN_NOMUTEX;
  switch (mode) {
    case Mode::kReadWriteCreate:
      flags |= SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE;
      break;
    case Mode::kReadWrite:
      flags |= SQLITE_OPEN_READWRITE;
      break;
    case Mode::kReadOnly:
      flags |= SQLITE_OPEN_READONLY;
      break;
    case Mode::kImmutable:
      flags |= SQLITE_OPEN_READONLY | SQLITE_OPEN_URI;
      break;
  }
  sqlite3* db = nullptr;
  const std::string name = mode == Mode::kImmutable ? file_uri(path, "immutable=1") : path.string();
  int rc = sqlite3_open_v2(name.c_str(), &db, flags, nullptr);
  if (rc != SQLITE_OK) {
    std::string message =
        "cannot open " + path.string() + ": " + (db ? sqlite3_errmsg(db) : sqlite3_errstr(rc));
    sqlite3_close_v2(db);
    throw SqliteError(message, rc);
  }
  sqlite3_extended_result_codes(db, 1);
  sqlite3_busy_timeout(db, kBusyTimeoutMs);
  return Database(db);
}

bool SqliteError::data_fault() const {
  const int primary = code_ & 0xff;
  return primary == SQLITE_CONSTRAINT || primary == SQLITE_TOOBIG || primary == SQLITE_MISMATCH;
}

Database::Database(sqlite3* db) : db_(db), cache_(std::make_unique<StatementCache>()) {}
Database::Database(Database&& other) noexcept
    : db_(std::exchange(other.db_, nullptr)), cache_(std::move(other.cache_)) {}
Database& Database::operator=(Database&& other) noexcept {
  std::swap(db_, other.db_);
  std::swap(cache_, other.cache_);
  return *this;
}
Database::~Database() {
  cache_.reset();  // finalizes the idle statements, which would keep the connection open
  sqlite3_close_v2(db_);
}

void Database::exec(std::string_view sql) {
  std::string owned(sql);
  char* error = nullptr;
  int rc = sqlite3_exec(db_, owned.c_str(), nullptr, nullptr, &error);
  if (rc != SQLITE_OK) {
    const std::string message = error ? error : sqlite3_errstr(rc);
    sqlite3_free(error);
    fail_with(rc, message, "");
  }
}

Statement Database::prepare(std::string_view sql) {
  sqlite3_stmt* stmt = nullptr;
  int rc = sqlite3_prepare_v2(db_, sql.data(), static_cast<int>(sql.size()), &stmt, nullptr);
  if (rc != SQLITE_OK) fail(db_, rc, "prepare");
  return Statement(db_, stmt);
}

Statement Database::prepare_cached(std::string_view sql) {
  if (sqlite3_stmt* stmt = cache_->take(sql)) return Statement(db_, stmt, cache_.get());
  Statement fresh = prepare(sql);
  fresh.cache_ = cache_.get();
  return fresh;
}

std::int64_t Database::pragma_int(std::string_view name) {
  auto stmt = prepare("PRAGMA " + std::string(name));
  stmt.step();
  return stmt.column_int(0);
}

void Database::define_function(const std::string& name, int arity, ScalarFunction body,
                               void* user_data) {
  const int rc =
      sqlite3_create_function_v2(db_, name.c_str(), arity, SQLITE_UTF8 | SQLITE_DIRECTONLY,
                                 user_data, body, nullptr, nullptr, nullptr);
  if (rc != SQLITE_OK)
    throw SqliteError("cannot register " + name + ": " + std::string(sqlite3_errstr(rc)), rc);
}

void Database::remove_function(const std::string& name, int arity) noexcept {
  sqlite3_create_function_v2(db_, name.c_str(), arity, SQLITE_UTF8, nullptr, nullptr, nullptr,
                             nullptr, nullptr);
}

std::int64_t Database::last_insert_rowid() const { return sqlite3_last_insert_rowid(db_); }
int Database::changes() const { return sqlite3_changes(db_); }

Statement::Statement(Statement&& other) noexcept
    : db_(other.db_), stmt_(std::exchange(other.stmt_, nullptr)), cache_(other.cache_) {}
Statement& Statement::operator=(Statement&& other) noexcept {
  std::swap(db_, other.db_);
  std::swap(stmt_, other.stmt_);
  std::swap(cache_, other.cache_);
  return *this;
}
Statement::~Statement() {
  if (cache_ != nullptr && stmt_ != nullptr) {
    cache_->give_back(stmt_);
  } else {
    sqlite3_finalize(stmt_);
  }
}

void Statement::check(int rc) const {
  if (rc != SQLITE_OK) fail(db_, rc, "bind");
}

Statement& Statement::bind(int index, std::int64_t value) {
  check(sqlite3_bind_int64(stmt_, index, value));
  return *this;
}
Statement& Statement::bind(int index, double value) {
  check(sqlite3_bind_double(stmt_, index, value));
  return *this;
}
Statement& Statement::bind(int index, std::string_view value) {
  check(
      sqlite3_bind_text64(stmt_, index, value.data(), value.size(), SQLITE_TRANSIENT, SQLITE_UTF8));
  return *this;
}
Statement& Statement::bind_blob(int index, std::span<const std::byte> value) {
  check(sqlite3_bind_blob64(stmt_, index, value.data(), value.size(), SQLITE_TRANSIENT));
  return *this;
}
Statement& Statement::bind_null(int index) {
  check(sqlite3_bind_null(stmt_, index));
  return *this;
}

bool Statement::step() {
  int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  fail(db_, rc, sqlite3_sql(stmt_));
}

void Statement::run() {
  while (step()) {
  }
  reset();
}

void Statement::reset() { sqlite3_reset(stmt_); }

bool Statement::is_null(int column) const {
  return sqlite3_column_type(stmt_, column) == SQLITE_NULL;
}
std::int64_t Statement::column_int(int column) const { return sqlite3_column_int64(stmt_, column); }
double Statement::column_double(int column) const { return sqlite3_column_double(stmt_, column); }
std::string Statement::column_text(int column) const {
  const unsigned char* text = sqlite3_column_text(stmt_, column);
  return text ? std::string(reinterpret_cast<const char*>(text),
                            static_cast<std::size_t>(sqlite3_column_bytes(stmt_, column)))
              : std::string();
}
std::optional<std::string> Statement::column_optional_text(int column) const {
  if (is_null(column)) return std::nullopt;
  return column_text(column);
}
std::optional<std::string_view> Statement::column_text_view(int column) const {
  const unsigned char* text = sqlite3_column_text(stmt_, column);
  if (text == nullptr) return std::nullopt;  // NULL (or out of memory, which SQLite reports so)
  return std::string_view(reinterpret_cast<const char*>(text),
                          static_cast<std::size_t>(sqlite3_column_bytes(stmt_, column)));
}
std::optional<std::int64_t> Statement::column_optional_int(int column) const {
  if (is_null(column)) return std::nullopt;
  return column_int(column);
}
std::optional<double> Statement::column_optional_double(int column) const {
  if (is_null(column)) return std::nullopt;
  return column_double(column);
}
std::vector<std::byte> Statement::column_blob(int column) const {
  const auto* data = static_cast<const std::byte*>(sqlite3_column_blob(stmt_, column));
  return std::vector<std::byte>(data, data + sqlite3_column_bytes(stmt_, column));
}

Transaction::Transaction(Database& db) : db_(db) { db_.exec("BEGIN IMMEDIATE"); }
Transaction::~Transaction() {
  if (open_) sqlite3_exec(db_.handle(), "ROLLBACK", nullptr, nullptr, nullptr);
}
void Transaction::commit() {
  db_.exec("COMMIT");
  open_ = false;
}

ReadTransaction::ReadTransaction(Database& db)
    : db_(db), owns_(sqlite3_get_autocommit(db.handle()) != 0) {
  if (owns_) db_.exec("BEGIN");
}
ReadTransaction::~ReadTransaction() {
  if (owns_) sqlite3_exec(db_.handle(), "COMMIT", nullptr, nullptr, nullptr);
}

}  // namespace lost3dsg
