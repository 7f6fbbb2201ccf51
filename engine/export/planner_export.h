// engine/export/planner_export.h: the scene for a language-model planner ("format":
// "lost3dsg.planner/1", docs/planning.md, schema docs/planner.schema.json): rooms -> surfaces ->
// objects, each object one compact row (centre and size in whole centimetres, when it was last
// seen), fitted to a token budget by collapsing the least relevant rooms first.
// Contract: deterministic for a given database and options (members in alphabetical order,
// lists by node id, "seen_s_ago" counted from PlannerOptions::now or the scene's last frame);
// node ids are the database's, stable for a node's whole life. Read in one read transaction.
// Errors: ExportError, naming the value, for an unknown room to expand, a --since revision
// that does not exist or comes after the export's, and a budget too small for what must stay
// expanded; SqliteError when the database fails.
// Thread safety: uses the Store's thread.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/export/scene_snapshot.h"
#include "engine/store/store.h"

namespace lost3dsg {

struct PlannerOptions {
  std::int64_t revision = 0;  //!< the scene right after this revision; 0 = empty scene
  //! Unix seconds that "seen_s_ago" counts from; nullopt: the stamp of the last frame at the
  //! revision (scene time, so that the same database always exports the same text).
  std::optional<double> now;
  std::optional<std::int64_t> max_tokens;  //!< the budget (tokens.h's estimate); none: no limit
  //! Nodes a phrase found (the query layer finds them, the caller passes them): they, their
  //! surface and their room stay expanded whatever the budget. Ids not alive are ignored.
  std::vector<std::int64_t> focus;
  std::optional<std::string> focus_phrase;  //!< reported with the focus; nullopt: no focus
  std::vector<std::string> expand;          //!< rooms (name or label) always shown in full
  bool collapse = false;  //!< rooms neither expanded nor focused show counts per label only
  //! Only what differs between the scene right after this revision and the export's: added,
  //! moved (centre or parent), changed (attributes, state, size) and removed nodes.
  std::optional<std::int64_t> since;
};

//! The planner JSON of the scene (docs/planning.md). Throws ExportError (see the header).
nlohmann::json export_planner(Store& store, const PlannerOptions& options);

}  // namespace lost3dsg
