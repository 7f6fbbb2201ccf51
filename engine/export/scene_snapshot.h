// engine/export/scene_snapshot.h: the scene at a revision as owned, typed nodes in their
// hierarchy (rooms -> surfaces -> objects), the common input of the planner export and the
// interchange formats (docs/planning.md). The JSON export (scene_export.h) keeps its own faster
// reader; this one is for exports that reshape the scene rather than copy it.
// Contract: everything is read in one read transaction, so a writer committing meanwhile changes
// nothing of it; lists are ordered by node id; removed nodes are absent. Throws SqliteError.
// Thread safety: a Snapshot is a plain value; reading one uses the Store's thread.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/store/scene_graph.h"
#include "engine/store/scene_reader.h"
#include "engine/store/store.h"

namespace lost3dsg {

//! A node alive at the snapshot's revision, and the frame of its last detection by then.
struct SnapshotNode {
  Node node;
  std::optional<FrameMark> last_seen;  //!< nullopt: never detected (a map node)
  //! What people call it: the map name if it has one, else the label.
  const std::string& display() const { return node.name ? *node.name : node.label; }
};

//! A supporting surface and the nodes whose parent it is.
struct SurfaceView {
  const SnapshotNode* surface = nullptr;
  std::vector<const SnapshotNode*> objects;
};

//! A room, its surfaces and the objects that rest on no surface of it.
struct RoomView {
  const SnapshotNode* room = nullptr;
  std::vector<SurfaceView> surfaces;
  std::vector<const SnapshotNode*> objects;
};

struct Snapshot {
  std::int64_t revision = 0;
  std::optional<FrameMark> frame;  //!< the last frame at or before the revision
  //! Every node alive at the revision, by id. The views below point into it: a Snapshot is
  //! moved, never copied (the map's nodes keep their addresses when it moves).
  std::map<std::int64_t, SnapshotNode> nodes;
  std::vector<RoomView> rooms;
  std::vector<SurfaceView> loose_surfaces;    //!< surfaces in no room
  std::vector<const SnapshotNode*> unplaced;  //!< objects in no room and on no surface
  Snapshot() = default;
  Snapshot(Snapshot&&) = default;
  Snapshot& operator=(Snapshot&&) = default;
  Snapshot(const Snapshot&) = delete;
  Snapshot& operator=(const Snapshot&) = delete;
};

//! The scene right after `revision` (0: the empty scene). Uncertain nodes stay at their place
//! (their state says so). An object whose parent is a surface is under that surface, one whose
//! parent is a room rests on none of its surfaces, any other is unplaced.
Snapshot snapshot_at(Store& store, std::int64_t revision);

//! What differs between two scenes, node ids in ascending order. Boxes are compared exactly (to
//! 1e-9 m), not rounded: a box corrected by a millimetre is a change the database recorded.
struct SceneChanges {
  std::vector<std::int64_t> added;    //!< alive in the later scene, not in the earlier
  std::vector<std::int64_t> moved;    //!< its box centre or its parent differ
  std::vector<std::int64_t> changed;  //!< label, name, colour, material, description, state, size
  std::vector<std::int64_t> removed;  //!< alive in the earlier scene, not in the later
};

//! The changes from `then` to `now`; a node may be both moved and changed.
SceneChanges changes_between(const Snapshot& then, const Snapshot& now);

//! A request an export cannot honour (an unknown room, a revision out of range, a budget too
//! small); the message names the option and the value.
class ExportError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

//! The ids of the rooms called `names` (map name or label); ExportError for a name no room of
//! the snapshot has, naming it and the rooms there are.
std::set<std::int64_t> rooms_named(const Snapshot& snapshot, const std::vector<std::string>& names);

}  // namespace lost3dsg
