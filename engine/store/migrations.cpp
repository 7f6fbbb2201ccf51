#include "engine/store/migrations.h"

#include <cstdint>
#include <stdexcept>
#include <string>

namespace lost3dsg {

int latest_schema_version() { return embedded_migrations().back().version; }

int check_not_newer(Database& db) {
  const int current = static_cast<int>(db.pragma_int("user_version"));
  if (current > latest_schema_version()) {
    throw std::runtime_error("database schema version " + std::to_string(current) +
                             " is newer than this lost3dsg (schema " +
                             std::to_string(latest_schema_version()) + "): upgrade lost3dsg");
  }
  return current;
}

void migrate(Database& db) {
  // The version is read inside the write transaction: two processes opening a new file at once
  // take turns, and the second finds the schema up to date.
  Transaction transaction(db);
  const int current = check_not_newer(db);
  for (const Migration& migration : embedded_migrations()) {
    if (migration.version <= current) continue;
    db.exec(migration.sql);
    db.exec("PRAGMA user_version = " + std::to_string(migration.version));
    // A migration may rewrite the schema's text in place (004): a new schema cookie makes every
    // connection, this one included, parse it again. A cookie that only grows is harmless.
    db.exec("PRAGMA schema_version = " + std::to_string(db.pragma_int("schema_version") + 1));
  }
  transaction.commit();
}

}  // namespace lost3dsg
