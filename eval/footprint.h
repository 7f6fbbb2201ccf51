// eval/footprint.h: the bytes a database spends, by purpose (docs/evaluation.md's "Memory
// footprint"), from SQLite's dbstat: record payload and whole pages per table and index, the
// file's size and, for comparison, the size of a fresh database holding the schema alone.
// measure_footprint reads the store and creates (then removes) an empty database in a temporary
// folder; it throws std::runtime_error when either fails. A Store belongs to one thread, and so
// does its measurement; footprint_json is pure.
#pragma once

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "engine/store/store.h"

namespace lost3dsg::sim {

struct Footprint {
  std::int64_t nodes = 0;  //!< surface and object nodes ever stored (rooms excluded)
  std::map<std::string, TableSpace> tables;  //!< by table or index name
  std::int64_t file_bytes = 0;
  std::int64_t empty_file_bytes = 0;  //!< a fresh database: the schema alone
};

Footprint measure_footprint(Store& store);

//! {"nodes", "file_bytes", "empty_file_bytes", "bytes_per_object": {"graph", "node_embeddings",
//! "embedding_cache", "history", "all", "file_growth"}, "tables": {name: {"payload", "pages"}}};
//! bytes per object divide payload sums by the nodes (by 1 when there are none).
nlohmann::json footprint_json(const Footprint& footprint);

}  // namespace lost3dsg::sim
