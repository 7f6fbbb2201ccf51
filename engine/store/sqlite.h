// engine/store/sqlite.h: a thin RAII layer over the SQLite C API.
// Errors throw lost3dsg::SqliteError with SQLite's message; a Statement is bound and stepped in
// place. Thread safety: a Database and its Statements belong to one thread at a time.
#pragma once

#include <sqlite3.h>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace lost3dsg {

class SqliteError : public std::runtime_error {
 public:
  SqliteError(const std::string& what, int code) : std::runtime_error(what), code_(code) {}
  //! The SQLite result code (SQLITE_BUSY, SQLITE_NOTADB, ...).
  int code() const { return code_; }
  //! The data written broke a rule of the schema (a constraint, a size limit, a type): the
  //! input's fault, unlike a full disk, an I/O error or a corrupt file, which are the store's.
  bool data_fault() const;

 private:
  int code_;
};

class Statement;
class StatementCache;

//! An open connection. Move-only; closes on destruction.
class Database {
 public:
  //! kImmutable: read-only, and SQLite told the file never changes (its URI parameter
  //! immutable=1): no lock and no -shm file, for a file in a folder we cannot write.
  enum class Mode { kReadWriteCreate, kReadWrite, kReadOnly, kImmutable };

  //! Opens `path` (":memory:" for a private in-memory database). Throws SqliteError.
  static Database open(const std::filesystem::path& path, Mode mode);

  Database(Database&& other) noexcept;
  Database& operator=(Database&& other) noexcept;
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;
  ~Database();

  //! Runs one or more statements that return no rows of interest.
  void exec(std::string_view sql);
  //! Prepares one statement; the Statement must not outlive this Database.
  Statement prepare(std::string_view sql);
  //! The same, compiled once per connection: on destruction the Statement is reset, its
  //! bindings cleared, and kept for the next prepare_cached() of the same text (a text in use
  //! gets a second, uncached statement). For fixed statements run per node or per query, whose
  //! compilation would cost more than running them; never for text that varies.
  Statement prepare_cached(std::string_view sql);
  //! The integer a `PRAGMA name` query returns (user_version, schema_version, ...).
  std::int64_t pragma_int(std::string_view name);
  //! A scalar SQL function's body, as SQLite calls it: it answers through sqlite3_result_*().
  using ScalarFunction = void (*)(sqlite3_context* context, int argc, sqlite3_value** argv);
  //! Defines SQL function `name` of `arity` arguments on this connection, callable from
  //! top-level SQL only (SQLITE_DIRECTONLY: not from a view, trigger or the schema). `user_data`
  //! reaches `body` through sqlite3_user_data() and must outlive the definition. Throws
  //! SqliteError naming the function.
  void define_function(const std::string& name, int arity, ScalarFunction body, void* user_data);
  //! Removes the definition of `name` with `arity` arguments, if any.
  void remove_function(const std::string& name, int arity) noexcept;
  std::int64_t last_insert_rowid() const;
  int changes() const;
  sqlite3* handle() const { return db_; }

 private:
  explicit Database(sqlite3* db);
  sqlite3* db_ = nullptr;
  std::unique_ptr<StatementCache> cache_;  //!< idle statements of prepare_cached()
};

//! A prepared statement. bind() positions start at 1. step() returns true while a row is ready.
class Statement {
 public:
  Statement(Statement&& other) noexcept;
  Statement& operator=(Statement&& other) noexcept;
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  ~Statement();

  Statement& bind(int index, std::int64_t value);
  Statement& bind(int index, int value) { return bind(index, static_cast<std::int64_t>(value)); }
  Statement& bind(int index, double value);
  Statement& bind(int index, std::string_view value);
  Statement& bind(int index, const char* value) { return bind(index, std::string_view(value)); }
  Statement& bind_blob(int index, std::span<const std::byte> value);
  Statement& bind_null(int index);
  template <typename T>
  Statement& bind(int index, const std::optional<T>& value) {
    return value ? bind(index, *value) : bind_null(index);
  }

  //! Advances to the next row; false when done. Throws SqliteError on failure.
  bool step();
  //! Steps a statement that returns no rows, then resets it for reuse.
  void run();
  //! Resets for re-execution; keeps the bindings.
  void reset();

  bool is_null(int column) const;
  std::int64_t column_int(int column) const;
  double column_double(int column) const;
  std::string column_text(int column) const;
  std::optional<std::string> column_optional_text(int column) const;
  //! The text without a copy, nullopt for NULL; valid until the next step(), reset() or column
  //! call on this column.
  std::optional<std::string_view> column_text_view(int column) const;
  std::optional<std::int64_t> column_optional_int(int column) const;
  std::optional<double> column_optional_double(int column) const;
  std::vector<std::byte> column_blob(int column) const;

 private:
  friend class Database;
  Statement(sqlite3* db, sqlite3_stmt* stmt, StatementCache* cache = nullptr)
      : db_(db), stmt_(stmt), cache_(cache) {}
  void check(int rc) const;
  sqlite3* db_ = nullptr;
  sqlite3_stmt* stmt_ = nullptr;
  StatementCache* cache_ = nullptr;  //!< where the statement goes back to, if it came from there
};

//! Begins IMMEDIATE on construction; rolls back on destruction unless commit() was called.
class Transaction {
 public:
  explicit Transaction(Database& db);
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  ~Transaction();
  void commit();

 private:
  Database& db_;
  bool open_ = true;
};

//! A read transaction: every statement until its destruction sees the same committed state,
//! even while another connection commits (WAL). Inside a transaction already open it does
//! nothing, the enclosing one holding the snapshot. Ends without writing anything.
class ReadTransaction {
 public:
  explicit ReadTransaction(Database& db);
  ReadTransaction(const ReadTransaction&) = delete;
  ReadTransaction& operator=(const ReadTransaction&) = delete;
  ~ReadTransaction();

 private:
  Database& db_;
  bool owns_;
};

}  // namespace lost3dsg
