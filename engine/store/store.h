// engine/store/store.h: the SQLite database that is the single source of truth (schema/,
// docs/schema.md). Opening migrates the schema and registers the similarity SQL functions (lsf,
// cosine, ..., engine/similarity/sqlite_functions.h); revisions, and how to read the scene at one,
// are resolved here. Writes happen through the scene update (engine/tracking/scene_update.h), one
// transaction per revision. A Store belongs to one thread.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "engine/base/frame.h"
#include "engine/store/read_only_sql.h"
#include "engine/store/sqlite.h"
#include "engine/store/writer_lock.h"

namespace lost3dsg {

enum class OpenMode {
  kCreate,    //!< read-write; creates the file if missing
  kExisting,  //!< read-write; the file must exist
  kReadOnly,  //!< no query can modify the database (SQLITE_OPEN_READONLY and query_only)
};

//! How the node versions alive right after a past revision R are read fastest
//! (docs/query-language.md, "Performance").
enum class VersionsAccess {
  kAliveIndex,  //!< node_versions_alive (rev_to, rev_from): few versions ended after R
  kByNode,      //!< per node, its last version started at or before R (primary key)
};

//! A perception source's place in its stream (table sources).
struct SourceState {
  std::optional<std::int64_t> last_seq;  //!< nullopt: no frame applied yet
  Mode mode = Mode::kExploration;
};

//! An input line that was rejected (table dead_letters), with why.
struct DeadLetter {
  std::string input;  //!< the file name, or "-"
  std::int64_t line_no = 0;
  std::string_view line;             //!< the raw bytes, as received (or their start)
  std::optional<std::string> field;  //!< the offending field's path, if one
  std::string error;                 //!< the message, naming line, field and value
  std::size_t line_bytes = 0;        //!< the whole line's length, when `line` is only its start
};

//! Of a dead letter's line the store keeps at most this (and the whole line's length).
inline constexpr std::size_t kMaxDeadLetterBytes = std::size_t{1} << 20;

//! A dead letter as stored, owning its bytes.
struct StoredDeadLetter {
  double received_at = 0;  //!< Unix seconds
  std::string input;
  std::int64_t line_no = 0;
  std::string line;  //!< the raw bytes, exactly as received (not necessarily UTF-8), or their start
  std::optional<std::string> field;
  std::string error;
  std::int64_t line_bytes = 0;  //!< the whole line's length; more than line.size(): line is cut
};

//! How far a followed file was consumed (table input_positions): whole lines only.
struct InputPosition {
  std::string input;  //!< the path as given
  std::int64_t device = 0, inode = 0;
  std::int64_t offset = 0;   //!< bytes
  std::int64_t line_no = 0;  //!< lines
};

//! The space one table or index occupies: its records' bytes, and its pages' bytes.
struct TableSpace {
  std::int64_t payload = 0;
  std::int64_t pages = 0;
};

//! What a commit survives (PRAGMA synchronous in WAL mode, docs/running-on-a-robot.md).
enum class Sync {
  kNormal,  //!< a crash of the process loses nothing; a power loss may lose the last commits
  kFull,    //!< a power loss loses nothing committed either; every commit waits for the disk
};

class Store {
 public:
  //! Opens `path` and brings its schema up to date (except read-only). Throws std::runtime_error
  //! naming the file when it is not a lost3dsg database (a foreign SQLite or non-SQLite file is
  //! left unmodified), or when it comes from a newer lost3dsg. Opened for writing, the Store holds
  //! the database's writer lock (engine/store/writer_lock.h) until it is destroyed, waiting for
  //! another writer as `wait` says; WriterBusy when it cannot. ":memory:" takes no lock.
  static Store open(const std::filesystem::path& path, OpenMode mode, const WriterWait& wait = {});

  Database& db() { return db_; }
  const std::filesystem::path& path() const { return path_; }

  //! For a connection that reads much and long (the shell, a daemon, a planner holding the
  //! Store): maps up to 1 GiB of the file into memory, so that a page read again costs no system
  //! call and no copy. Reading the scene at a past revision again is then about twice as fast,
  //! but the first read of every page becomes a page fault, which made a process that reads once
  //! (lost3dsg export) 3 times slower on the development VM (bench/query_bench.cpp).
  void map_into_memory();

  //! Runs `body` in one write transaction: committed when it returns, rolled back when it throws.
  void in_transaction(const std::function<void()>& body);

  //! The source's last applied seq and mode; a source never seen has none and the database's.
  SourceState source_state(const std::string& source);
  //! Stores the source's state (inside the caller's transaction, if any).
  void save_source_state(const std::string& source, const SourceState& state);
  //! The mode a source never seen starts in (table database_mode).
  Mode database_mode();
  //! Every source seen, with its mode, ordered by name.
  std::vector<std::pair<std::string, Mode>> source_modes();
  //! Sets the mode of every source seen and the database's (inside the caller's transaction).
  void set_every_mode(Mode mode);
  //! Records a rejected line, at most its first kMaxDeadLetterBytes; it changes no scene data.
  //! The same line rejected again at the same place of the same input (a replayed file) is not
  //! recorded twice: returns false then.
  bool record_dead_letter(const DeadLetter& letter);
  //! Every dead letter, in the order recorded.
  std::vector<StoredDeadLetter> dead_letters();
  //! Where a followed file was left; nullopt if never.
  std::optional<InputPosition> input_position(const std::string& input);
  void save_input_position(const InputPosition& position);
  //! For a writable store; the default is Sync::kNormal.
  void set_sync(Sync sync);

  //! The latest committed revision; 0 for an empty database.
  std::int64_t head_revision();
  //! The revision right after the last frame with seq <= `seq` was applied; nullopt if none.
  std::optional<std::int64_t> revision_at_seq(std::int64_t seq);
  //! The last revision whose frame stamp is <= `stamp` (Unix seconds); nullopt if none.
  std::optional<std::int64_t> revision_at_stamp(double stamp);
  //! Whether revision `rev` exists (0, the empty scene, always does).
  bool has_revision(std::int64_t rev);
  //! The highest node id given, 0 before the first: ids are given in increasing order, so about
  //! the number of nodes ever created.
  std::int64_t max_node_id();

  //! Until its destruction, every read through this Store sees the same committed state, even
  //! while another writer commits; inside a transaction already open it does nothing.
  [[nodiscard]] ReadTransaction read_snapshot() { return ReadTransaction(db_); }

  // ---- for people and measurements, not for the scene update

  //! The database's size in bytes: all of its pages.
  std::int64_t file_bytes();
  //! Every table and index, by name, with the space it occupies (SQLite's dbstat).
  std::map<std::string, TableSpace> space_by_table();
  //! The statements that create the schema, or only table or index `name` (a table with its
  //! indexes), ordered by table; none when there is no such name.
  std::vector<std::string> schema_sql(std::optional<std::string_view> name);
  //! Runs one statement a person typed and returns every row, refusing whatever could write,
  //! whatever the connection allows: it must be one statement starting with SELECT, WITH, VALUES,
  //! EXPLAIN or PRAGMA, read-only for SQLite (sqlite3_stmt_readonly), and is authorised piece by
  //! piece: no ATTACH, no PRAGMA that sets a value, no load_extension(). Within `bounds`: a
  //! statement running longer, or making a longer value, is stopped. Throws std::runtime_error,
  //! naming `origin` (".sql") when refused or stopped and with SQLite's message when it fails.
  SqlAnswer run_read_only_sql(std::string_view sql, std::string_view origin,
                              const SqlBounds& bounds = {});

  //! The faster way to read the versions alive right after `revision`: per node (two primary-key
  //! lookups each, in key order: nearly sequential pages), unless fewer versions ended after it
  //! than a quarter of the nodes ever created (one random lookup each through the index).
  VersionsAccess versions_access(std::int64_t revision);
  //! "FROM ... WHERE ..." of a select of the versions alive right after the revision bound as
  //! `revision_param` (e.g. "?1"), one row per node alive then: node_versions as `v`, nodes as
  //! `n`, in no particular order. Further conditions may follow with AND.
  static std::string versions_alive_at(VersionsAccess access, std::string_view revision_param);

 private:
  Store(std::optional<WriterLock> lock, Database db, std::filesystem::path path)
      : lock_(std::move(lock)), db_(std::move(db)), path_(std::move(path)) {}
  std::optional<WriterLock> lock_;  //!< held while writable; declared first: released last
  Database db_;
  std::filesystem::path path_;
};

}  // namespace lost3dsg
