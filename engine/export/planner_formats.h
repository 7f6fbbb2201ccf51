// engine/export/planner_formats.h: the scene in the layouts published planners already read
// (docs/planning.md, "SayPlan" and "ConceptGraphs"), so that their prompts work unchanged.
// Contract: deterministic (ordered by node id, members alphabetical); ids derived from node ids,
// stable for a node's whole life; read in one read transaction. Errors: ExportError naming an
// unknown room to expand; SqliteError when the database fails.
// Thread safety: uses the Store's thread.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/export/planner_export.h"
#include "engine/store/store.h"

namespace lost3dsg {

struct SayPlanOptions {
  std::int64_t revision = 0;  //!< the scene right after this revision
  //! SayPlan's collapsed view: rooms and poses only, but for the rooms in `expand`.
  bool collapse = false;
  std::vector<std::string> expand;  //!< rooms (name or label) whose assets and objects show
};

//! SayPlan's layout: "nodes" grouped as room, pose, agent, asset (our surfaces), object; "links"
//! as "a<->b"; an object's place as its state, ontop_of(ASSET) or inside_of(ROOM).
nlohmann::json export_sayplan(Store& store, const SayPlanOptions& options);

//! ConceptGraphs' planner input: a flat list of every surface and object, each with id,
//! object_tag, caption, bbox_center and bbox_extent (metres, rounded to 0.1 m as it rounds).
nlohmann::json export_conceptgraphs(Store& store, std::int64_t revision);

}  // namespace lost3dsg
