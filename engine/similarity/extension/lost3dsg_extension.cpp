// engine/similarity/extension/lost3dsg_extension.cpp: the similarity SQL functions as a loadable
// SQLite extension, for the sqlite3 shell and any other SQLite host:
//   sqlite3 scene.db '.load build/liblost3dsg' "SELECT colour_similarity('red', 'crimson')"
// SQLite calls the entry point once per connection that loads it. Without an explicit entry point
// SQLite derives it from the file name's letters only, "sqlite3_lostdsg_init" (the digit of
// lost3dsg is dropped), so that name is exported too. The entry point registers the functions
// of sqlite_functions.h with our default options, the default word vectors (data_dir(), loaded on
// first use) and WordNet if installed. Every SQLite call of this module goes through the host's
// sqlite3_api table (sqlite_functions.cpp is compiled here with LOST3DSG_SQLITE_EXTENSION), so
// the extension works with whatever SQLite the host links, never with a second copy.
#include <sqlite3ext.h>
SQLITE_EXTENSION_INIT1

#include <exception>

#include "engine/similarity/sqlite_functions.h"

extern "C" __attribute__((visibility("default"))) int sqlite3_lost3dsg_init(
    sqlite3* db, char** error_message, const sqlite3_api_routines* api) {
  SQLITE_EXTENSION_INIT2(api);
  try {
    lost3dsg::register_similarity_functions(db, lost3dsg::SimilarityContext{});
  } catch (const std::exception& e) {
    if (error_message != nullptr) *error_message = sqlite3_mprintf("lost3dsg: %s", e.what());
    return SQLITE_ERROR;
  }
  return SQLITE_OK;
}

//! The entry point SQLite derives from "liblost3dsg.so" (letters only): the same as above.
extern "C" __attribute__((visibility("default"))) int sqlite3_lostdsg_init(
    sqlite3* db, char** error_message, const sqlite3_api_routines* api) {
  return sqlite3_lost3dsg_init(db, error_message, api);
}
