#include "engine/migrations.h"

#include <stdexcept>
#include <string>

namespace lost3dsg {

int latest_schema_version() { return embedded_migrations().back().version; }

static int user_version(Database& db) {
  auto stmt = db.prepare("PRAGMA user_version");
  stmt.step();
  return static_cast<int>(stmt.column_int(0));
}

void migrate(Database& db) {
  const int current = user_version(db);
  if (current > latest_schema_version()) {
    throw std::runtime_error("database schema version " + std::to_string(current) +
                             " is newer than this lost3dsg (schema " +
                             std::to_string(latest_schema_version()) + "): upgrade lost3dsg");
  }
  for (const Migration& migration : embedded_migrations()) {
    if (migration.version <= current) continue;
    Transaction transaction(db);
    db.exec(migration.sql);
    db.exec("PRAGMA user_version = " + std::to_string(migration.version));
    transaction.commit();
  }
}

}  // namespace lost3dsg
