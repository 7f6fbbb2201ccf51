#include "engine/store/store.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <stdexcept>

#include "engine/base/hash.h"
#include "engine/similarity/sqlite_functions.h"
#include "engine/store/migrations.h"
#include "engine/store/rows.h"

namespace lost3dsg {

namespace {

constexpr std::int64_t kApplicationId = 1278428243;  // 'L3DS', set by schema/001

// A file is ours, new (empty), or foreign. Read before anything is written, so that a foreign
// or corrupt file is never modified.
enum class FileKind { kOurs, kNew, kForeign };

FileKind classify(Database& db) {
  // One snapshot: a file being created by a writer is seen before or after its first commit,
  // never with the tables but not yet the application id.
  const ReadTransaction snapshot(db);
  std::int64_t application_id = db.pragma_int("application_id");
  if (application_id == kApplicationId) {
    // Our id is one number any program may set: the file is ours only with our history tables.
    auto ours = db.prepare(
        "SELECT count(*) FROM sqlite_master WHERE type = 'table' AND name IN "
        "('revisions', 'nodes', 'node_versions', 'events', 'observations')");
    ours.step();
    return ours.column_int(0) == 5 && db.pragma_int("user_version") >= 1 ? FileKind::kOurs
                                                                         : FileKind::kForeign;
  }
  if (application_id != 0) return FileKind::kForeign;
  auto tables = db.prepare("SELECT count(*) FROM sqlite_master");
  tables.step();
  return tables.column_int(0) == 0 && db.pragma_int("user_version") == 0 ? FileKind::kNew
                                                                         : FileKind::kForeign;
}

//! Whether a reader of `path` is in a folder it cannot write, with no -wal file beside it.
bool unwritable_wal_folder(OpenMode mode, const std::filesystem::path& path) {
  if (mode != OpenMode::kReadOnly) return false;
  const std::filesystem::path folder = path.has_parent_path() ? path.parent_path() : ".";
  return access(folder.c_str(), W_OK) != 0 && !std::filesystem::exists(path.string() + "-wal");
}

// Throws, naming the first problem, unless SQLite's quick_check finds the file sound.
void refuse_damaged(Database& db, const std::string& name) {
  std::string first;
  try {
    auto check = db.prepare("PRAGMA quick_check(1)");
    if (check.step()) first = check.column_text(0);
  } catch (const SqliteError& error) {
    first = error.what();
  }
  if (first == "ok") return;
  throw std::runtime_error(name + ": the database is damaged (" + first +
                           "); nothing was written. lost3dsg check " + name +
                           " lists what is wrong; restore a copy");
}

}  // namespace

Store Store::open(const std::filesystem::path& path, OpenMode mode, const WriterWait& wait) {
  const std::string name = path.string();
  if (mode != OpenMode::kCreate && !std::filesystem::exists(path)) {
    throw std::runtime_error(name + ": no such database");
  }
  std::optional<WriterLock> lock;
  if (mode != OpenMode::kReadOnly && name != ":memory:") lock = WriterLock::acquire(path, wait);
  Database::Mode db_mode = mode == OpenMode::kCreate     ? Database::Mode::kReadWriteCreate
                           : mode == OpenMode::kExisting ? Database::Mode::kReadWrite
                                                         : Database::Mode::kReadOnly;
  Database db = Database::open(path, db_mode);
  FileKind kind;
  try {
    kind = classify(db);
  } catch (const SqliteError& error) {
    if (!unwritable_wal_folder(mode, path))
      throw std::runtime_error(name + ": not a lost3dsg database (" + error.what() + ")");
    // A WAL database whose folder we cannot write: SQLite cannot make the -shm file it reads
    // through. With no -wal file no writer is at work (it keeps one while open), so the file
    // is read as immutable.
    db = Database::open(path, Database::Mode::kImmutable);
    kind = classify(db);
  }
  if (kind == FileKind::kForeign) {
    throw std::runtime_error(name +
                             ": not a lost3dsg database (an SQLite file of another "
                             "application); refusing to touch it");
  }
  if (mode == OpenMode::kReadOnly) {
    if (kind == FileKind::kNew) throw std::runtime_error(name + ": empty, not a lost3dsg database");
    std::int64_t version = db.pragma_int("user_version");
    check_not_newer(db);
    if (version < latest_schema_version()) {
      throw std::runtime_error(name + ": schema version " + std::to_string(version) +
                               " is older than this lost3dsg's; open it once for writing "
                               "(lost3dsg ingest) to upgrade it");
    }
    db.exec("PRAGMA query_only = ON");
  } else {
    // A writer first reads every page's structure: a damaged file is reported before it is
    // written to, and not made worse (a reader is not held up by it).
    if (kind == FileKind::kOurs) refuse_damaged(db, name);
    // WAL: readers (shell, export) never block the writer. synchronous=NORMAL in WAL mode is
    // durable against a crash of the process; a power loss may lose the last commits, never
    // consistency. Foreign keys guard the references between history tables.
    db.exec("PRAGMA journal_mode = WAL");
    db.exec("PRAGMA synchronous = NORMAL");
    migrate(db);
  }
  db.exec("PRAGMA foreign_keys = ON");
  // The similarity functions (lsf, cosine, ...) on every connection; word vectors load lazily.
  register_similarity_functions(db.handle(), {});
  return Store(std::move(lock), std::move(db), path);
}

SourceState Store::source_state(const std::string& source) {
  auto stmt = db_.prepare_cached("SELECT last_seq, mode FROM sources WHERE source = ?1");
  stmt.bind(1, source);
  if (!stmt.step()) return {std::nullopt, database_mode()};
  return {stmt.column_optional_int(0), rows::parse_mode(stmt.column_text(1))};
}

void Store::save_source_state(const std::string& source, const SourceState& state) {
  auto stmt = db_.prepare_cached(
      "INSERT INTO sources (source, last_seq, mode) VALUES (?1, ?2, ?3) "
      "ON CONFLICT (source) DO UPDATE SET last_seq = excluded.last_seq, mode = excluded.mode");
  stmt.bind(1, source).bind(2, state.last_seq).bind(3, to_string(state.mode)).run();
}

Mode Store::database_mode() {
  auto stmt = db_.prepare_cached("SELECT mode FROM database_mode WHERE id = 1");
  return stmt.step() ? rows::parse_mode(stmt.column_text(0)) : Mode::kExploration;
}

std::vector<std::pair<std::string, Mode>> Store::source_modes() {
  auto stmt = db_.prepare("SELECT source, mode FROM sources ORDER BY source");
  std::vector<std::pair<std::string, Mode>> modes;
  while (stmt.step())
    modes.emplace_back(stmt.column_text(0), rows::parse_mode(stmt.column_text(1)));
  return modes;
}

void Store::set_every_mode(Mode mode) {
  db_.prepare("UPDATE sources SET mode = ?1 WHERE mode != ?1").bind(1, to_string(mode)).run();
  db_.prepare("UPDATE database_mode SET mode = ?1 WHERE id = 1").bind(1, to_string(mode)).run();
}

bool Store::record_dead_letter(const DeadLetter& letter) {
  const std::string_view kept = letter.line.substr(0, kMaxDeadLetterBytes);
  const std::size_t line_bytes = std::max(letter.line_bytes, letter.line.size());
  const std::uint64_t hash = fnv1a(&line_bytes, sizeof line_bytes, fnv1a(kept));
  char hash_hex[17];
  std::snprintf(hash_hex, sizeof hash_hex, "%016llx", static_cast<unsigned long long>(hash));
  auto stmt = db_.prepare_cached(
      "INSERT OR IGNORE INTO dead_letters "
      "(received_at, input, line_no, line, field, error, line_bytes, line_hash) "
      "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8)");
  stmt.bind(1, rows::wall_clock()).bind(2, letter.input).bind(3, letter.line_no);
  stmt.bind_blob(4, std::as_bytes(std::span(kept.data(), kept.size())));
  stmt.bind(5, letter.field).bind(6, letter.error);
  stmt.bind(7, static_cast<std::int64_t>(line_bytes)).bind(8, std::string(hash_hex));
  stmt.run();
  return db_.changes() > 0;
}

std::vector<StoredDeadLetter> Store::dead_letters() {
  auto stmt = db_.prepare(
      "SELECT received_at, input, line_no, line, field, error, line_bytes FROM dead_letters "
      "ORDER BY id");
  std::vector<StoredDeadLetter> letters;
  while (stmt.step()) {
    const std::vector<std::byte> line = stmt.column_blob(3);
    letters.push_back({stmt.column_double(0), stmt.column_text(1), stmt.column_int(2),
                       std::string(reinterpret_cast<const char*>(line.data()), line.size()),
                       stmt.column_optional_text(4), stmt.column_text(5), stmt.column_int(6)});
  }
  return letters;
}

std::optional<InputPosition> Store::input_position(const std::string& input) {
  auto stmt = db_.prepare_cached(
      "SELECT device, inode, offset, line_no FROM input_positions WHERE input = ?1");
  stmt.bind(1, input);
  if (!stmt.step()) return std::nullopt;
  return InputPosition{input, stmt.column_int(0), stmt.column_int(1), stmt.column_int(2),
                       stmt.column_int(3)};
}

void Store::save_input_position(const InputPosition& position) {
  auto stmt = db_.prepare_cached(
      "INSERT INTO input_positions (input, device, inode, offset, line_no) "
      "VALUES (?1, ?2, ?3, ?4, ?5) ON CONFLICT (input) DO UPDATE SET device = excluded.device, "
      "inode = excluded.inode, offset = excluded.offset, line_no = excluded.line_no");
  stmt.bind(1, position.input).bind(2, position.device).bind(3, position.inode);
  stmt.bind(4, position.offset).bind(5, position.line_no).run();
}

void Store::in_transaction(const std::function<void()>& body) {
  Transaction transaction(db_);
  body();
  transaction.commit();
}

void Store::set_sync(Sync sync) {
  db_.exec(sync == Sync::kFull ? "PRAGMA synchronous = FULL" : "PRAGMA synchronous = NORMAL");
}

std::int64_t Store::head_revision() {
  auto stmt = db_.prepare_cached("SELECT coalesce(max(rev), 0) FROM revisions");
  stmt.step();
  return stmt.column_int(0);
}

std::optional<std::int64_t> Store::revision_at_seq(std::int64_t seq) {
  auto stmt = db_.prepare_cached(
      "SELECT rev FROM revisions WHERE kind = 'frame' AND seq <= ?1 ORDER BY seq DESC, rev DESC "
      "LIMIT 1");
  stmt.bind(1, seq);
  if (!stmt.step()) return std::nullopt;
  return stmt.column_int(0);
}

std::optional<std::int64_t> Store::revision_at_stamp(double stamp) {
  auto stmt = db_.prepare_cached(
      "SELECT rev FROM revisions WHERE stamp <= ?1 ORDER BY stamp DESC, rev DESC LIMIT 1");
  stmt.bind(1, stamp);
  if (!stmt.step()) return std::nullopt;
  return stmt.column_int(0);
}

void Store::map_into_memory() { db_.exec("PRAGMA mmap_size = 1073741824"); }

VersionsAccess Store::versions_access(std::int64_t revision) {
  // Measured on 10,000 live nodes, 19,912 ever created and 1,000,000 versions (memory-mapped,
  // bench/query_bench.cpp): per node 3 to 4 us for each node alive at R and about 0.3 us for the
  // others; through the index about 2.4 us for every version that ended after R, which includes
  // the versions alive at R. The index wins only when the nodes ever created far outnumber them.
  const std::int64_t budget = max_node_id() / 4 + 16;
  auto probe = db_.prepare_cached(
      "SELECT count(*) FROM (SELECT 1 FROM node_versions WHERE rev_to > ?1 LIMIT ?2)");
  probe.bind(1, revision).bind(2, budget);
  probe.step();
  return probe.column_int(0) < budget ? VersionsAccess::kAliveIndex : VersionsAccess::kByNode;
}

std::string Store::versions_alive_at(VersionsAccess access, std::string_view revision_param) {
  const std::string r(revision_param);
  if (access == VersionsAccess::kAliveIndex) {
    return "FROM node_versions v CROSS JOIN nodes n ON n.id = v.node_id WHERE v.rev_to > " + r +
           " AND v.rev_from <= " + r;
  }
  // A node removed at or before R (its state is 'removed' and updated_rev the removal) has no
  // version alive at R: skipped without a lookup.
  return "FROM nodes n CROSS JOIN node_versions v ON v.node_id = n.id AND v.rev_from = "
         "(SELECT max(w.rev_from) FROM node_versions w WHERE w.node_id = n.id AND w.rev_from <= " +
         r + ") WHERE n.created_rev <= " + r +
         " AND NOT (n.state = 'removed' AND n.updated_rev <= " + r + ") AND v.rev_to > " + r;
}

bool Store::has_revision(std::int64_t rev) {
  if (rev == 0) return true;
  auto stmt = db_.prepare_cached("SELECT 1 FROM revisions WHERE rev = ?1");
  stmt.bind(1, rev);
  return stmt.step();
}

std::int64_t Store::max_node_id() {
  auto stmt = db_.prepare_cached("SELECT coalesce(max(id), 0) FROM nodes");
  stmt.step();
  return stmt.column_int(0);
}

std::int64_t Store::file_bytes() {
  auto pages =
      db_.prepare("SELECT page_count * page_size FROM pragma_page_count, pragma_page_size");
  return pages.step() ? pages.column_int(0) : 0;
}

std::map<std::string, TableSpace> Store::space_by_table() {
  auto stat =
      db_.prepare("SELECT s.name, SUM(s.payload), SUM(s.pgsize) FROM dbstat s GROUP BY s.name");
  std::map<std::string, TableSpace> space;
  while (stat.step()) space[stat.column_text(0)] = {stat.column_int(1), stat.column_int(2)};
  return space;
}

std::vector<std::string> Store::schema_sql(std::optional<std::string_view> name) {
  auto stmt = db_.prepare(
      "SELECT sql FROM sqlite_master WHERE sql IS NOT NULL AND (?1 IS NULL OR name = ?1 OR "
      "tbl_name = ?1) ORDER BY tbl_name, type DESC, name");
  stmt.bind(1, name);
  std::vector<std::string> statements;
  while (stmt.step()) statements.push_back(stmt.column_text(0));
  return statements;
}

}  // namespace lost3dsg
