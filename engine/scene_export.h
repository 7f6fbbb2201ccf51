// engine/scene_export.h: the scene at a revision as the JSON of spec/cli-and-export.md
// ("format": "lost3dsg.scene/1"), for planners, eval and tests.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>

#include "engine/store.h"

namespace lost3dsg {

struct ExportOptions {
  std::int64_t revision = 0;  //!< the scene right after this revision; 0 = empty scene
  bool provenance = false;    //!< add each object's [seq, detection index] list
};

//! Rooms -> surfaces -> objects as they were at `options.revision`; removed nodes are absent,
//! uncertain objects are listed under "uncertain". Deterministic: ordered by node id.
nlohmann::json export_scene(Store& store, const ExportOptions& options);

}  // namespace lost3dsg
