// engine/export/scene_export.h: the scene at a revision as the JSON of docs/export-format.md
// ("format": "lost3dsg.scene/1"), for planners, eval and tests.
#pragma once

#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "engine/store/store.h"

namespace lost3dsg {

struct ExportOptions {
  std::int64_t revision = 0;  //!< the scene right after this revision; 0 = empty scene
  bool provenance = false;    //!< add each object's [seq, detection index] list
};

//! Rooms -> surfaces -> objects as they were at `options.revision`; removed nodes are absent,
//! uncertain objects are listed under "uncertain". Deterministic: ordered by node id. Read in one
//! read transaction, so a writer committing meanwhile changes nothing of it. Throws SqliteError.
nlohmann::json export_scene(Store& store, const ExportOptions& options);

//! The same scene as compact JSON text (no white space, members in alphabetical order, numbers
//! as the shortest text that reads back the same), written without building the tree: at
//! 10,000 objects about twice as fast as export_scene(...).dump() (bench/query_bench.cpp).
//! A stored text that is not valid UTF-8 is written with U+FFFD for each invalid byte.
std::string export_scene_json(Store& store, const ExportOptions& options);

}  // namespace lost3dsg
