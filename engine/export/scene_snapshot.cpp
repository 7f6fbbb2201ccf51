#include "engine/export/scene_snapshot.h"

#include <algorithm>
#include <string>

namespace lost3dsg {

namespace {

//! Hangs every node under its parent; `snapshot.nodes` is complete and ordered by id, so every
//! list comes out ordered by id.
void build_hierarchy(Snapshot& snapshot) {
  std::map<std::int64_t, std::size_t> room_at, surface_at;  // node id -> index in its list
  for (const auto& [id, entry] : snapshot.nodes) {
    if (entry.node.layer != Layer::kRoom) continue;
    room_at[id] = snapshot.rooms.size();
    snapshot.rooms.push_back({&entry, {}, {}});
  }
  auto parent_room = [&](const Node& node) {
    return node.parent_id ? room_at.find(*node.parent_id) : room_at.end();
  };
  std::map<std::int64_t, std::pair<std::vector<SurfaceView>*, std::size_t>> surfaces;
  for (const auto& [id, entry] : snapshot.nodes) {
    if (entry.node.layer != Layer::kSupport) continue;
    auto room = parent_room(entry.node);
    std::vector<SurfaceView>& list =
        room != room_at.end() ? snapshot.rooms[room->second].surfaces : snapshot.loose_surfaces;
    surfaces[id] = {&list, list.size()};
    list.push_back({&entry, {}});
  }
  for (const auto& [id, entry] : snapshot.nodes) {
    if (entry.node.layer != Layer::kObject) continue;
    auto surface = entry.node.parent_id ? surfaces.find(*entry.node.parent_id) : surfaces.end();
    auto room = parent_room(entry.node);
    if (surface != surfaces.end()) {
      (*surface->second.first)[surface->second.second].objects.push_back(&entry);
    } else if (room != room_at.end()) {
      snapshot.rooms[room->second].objects.push_back(&entry);
    } else {
      snapshot.unplaced.push_back(&entry);
    }
  }
}

//! The first rooms' names, for a message.
std::string room_list(const Snapshot& snapshot) {
  std::string names;
  std::size_t n = 0;
  for (const RoomView& room : snapshot.rooms) {
    if (n++ == 10) return names + ", ...";
    names += (names.empty() ? "" : ", ") + room.room->display();
  }
  return names.empty() ? "none" : names;
}

}  // namespace

Snapshot snapshot_at(Store& store, std::int64_t revision) {
  const ReadTransaction transaction = store.read_snapshot();  // everything from one commit
  const SceneReader reader(store);
  Snapshot snapshot;
  snapshot.revision = revision;
  snapshot.frame = reader.last_frame_at(revision);
  const std::map<std::int64_t, FrameMark> sightings = reader.last_sightings_at(revision);
  reader.for_each_node_at(revision, [&](const NodeAtRevision& at) {
    SnapshotNode& entry = snapshot.nodes[at.id];
    entry.node = owned_node(at);
    if (auto it = sightings.find(at.id); it != sightings.end()) entry.last_seen = it->second;
  });
  build_hierarchy(snapshot);
  return snapshot;
}

SceneChanges changes_between(const Snapshot& then, const Snapshot& now) {
  SceneChanges changes;
  auto differ = [](const Eigen::Vector3d& x, const Eigen::Vector3d& y) {
    return (x - y).cwiseAbs().maxCoeff() > 1e-9;
  };
  for (const auto& [id, entry] : now.nodes) {
    auto before = then.nodes.find(id);
    if (before == then.nodes.end()) {
      changes.added.push_back(id);
      continue;
    }
    const Node &a = before->second.node, &b = entry.node;
    if (differ(a.box.min + a.box.max, b.box.min + b.box.max) || a.parent_id != b.parent_id)
      changes.moved.push_back(id);
    if (a.label != b.label || a.name != b.name || a.color != b.color || a.material != b.material ||
        a.description != b.description || a.state != b.state ||
        differ(a.box.max - a.box.min, b.box.max - b.box.min))
      changes.changed.push_back(id);
  }
  for (const auto& [id, entry] : then.nodes)
    if (now.nodes.count(id) == 0) changes.removed.push_back(id);
  return changes;
}

std::set<std::int64_t> rooms_named(const Snapshot& snapshot,
                                   const std::vector<std::string>& names) {
  std::set<std::int64_t> ids;
  for (const std::string& name : names) {
    auto room = std::find_if(snapshot.rooms.begin(), snapshot.rooms.end(), [&](const RoomView& r) {
      return r.room->display() == name || r.room->node.label == name;
    });
    if (room == snapshot.rooms.end()) {
      throw ExportError("--expand: no room \"" + name + "\" at revision " +
                        std::to_string(snapshot.revision) + " (rooms: " + room_list(snapshot) +
                        ")");
    }
    ids.insert(room->room->node.id);
  }
  return ids;
}

}  // namespace lost3dsg
