// engine/store/migrations.h: forward-only schema migrations, embedded from schema/*.sql at build
// time.
#pragma once

#include <string_view>
#include <vector>

#include "engine/store/sqlite.h"

namespace lost3dsg {

struct Migration {
  int version;            //!< NNN of schema/NNN_name.sql; PRAGMA user_version after applying it
  std::string_view name;  //!< file name without .sql
  std::string_view sql;
};

//! All migrations, ascending by version, consecutive from 1.
const std::vector<Migration>& embedded_migrations();

//! The schema version this build writes: the last migration's version.
int latest_schema_version();

//! Returns the schema version of `db`; throws std::runtime_error (naming both versions) if the
//! database is newer than this build.
int check_not_newer(Database& db);

//! Brings `db` to latest_schema_version(), all migrations in one write transaction (all or none).
//! Throws like check_not_newer().
void migrate(Database& db);

}  // namespace lost3dsg
