#include "engine/export/planner_formats.h"

#include <cmath>

#include "engine/export/scene_snapshot.h"

namespace lost3dsg {

namespace {

using nlohmann::json;

//! A node's id in SayPlan's graph: its label and node id ("table-2"), unique and stable; a room
//! is called by its name, as SayPlan's rooms are.
std::string sayplan_id(const SnapshotNode& node) {
  if (node.node.layer == Layer::kRoom) return node.display();
  return node.node.label + "-" + std::to_string(node.node.id);
}

//! Colour, material and description as SayPlan's free-text attributes; an uncertain node says
//! so there, SayPlan having no state for it.
std::string attributes(const Node& node) {
  std::string text;
  for (const auto* part : {&node.color, &node.material, &node.description}) {
    if (!*part) continue;
    if (!text.empty()) text += ", ";
    text += **part;
  }
  if (node.state == NodeState::kUncertain) text += text.empty() ? "uncertain" : ", uncertain";
  return text;
}

json sayplan_object(const SnapshotNode& object, const std::string& place) {
  return {{"id", sayplan_id(object)},
          {"affordances", {"pickup"}},
          {"attributes", attributes(object.node)},
          {"state", place}};
}

struct SayPlanGraph {
  json rooms = json::array(), poses = json::array(), assets = json::array();
  json objects = json::array(), links = json::array();

  void link(const std::string& a, const std::string& b) { links.push_back(a + "<->" + b); }

  //! A room's assets and objects, linked to it and to each other.
  void add_contents(const RoomView& room) {
    const std::string room_id = sayplan_id(*room.room);
    for (const SurfaceView& surface : room.surfaces) {
      const std::string asset = sayplan_id(*surface.surface);
      assets.push_back(
          {{"id", asset},
           {"room", room_id},
           {"affordances", {"place on"}},
           {"state",
            surface.surface->node.state == NodeState::kUncertain ? "uncertain" : "accessible"}});
      link(room_id, asset);
      for (const SnapshotNode* object : surface.objects) {
        objects.push_back(sayplan_object(*object, "ontop_of(" + asset + ")"));
        link(asset, sayplan_id(*object));
      }
    }
    for (const SnapshotNode* object : room.objects) {
      objects.push_back(sayplan_object(*object, "inside_of(" + room_id + ")"));
      link(room_id, sayplan_id(*object));
    }
  }
};

double tenth(double metres) { return std::round(metres * 10) / 10; }

json conceptgraphs_object(const SnapshotNode& entry) {
  const Node& node = entry.node;
  const Eigen::Vector3d centre = (node.box.min + node.box.max) / 2;
  const Eigen::Vector3d extent = node.box.max - node.box.min;
  std::string caption = node.description ? *node.description : node.label;
  return {{"id", node.id},
          {"object_tag", node.label},
          {"caption", caption},
          {"bbox_center", {tenth(centre.x()), tenth(centre.y()), tenth(centre.z())}},
          {"bbox_extent", {tenth(extent.x()), tenth(extent.y()), tenth(extent.z())}}};
}

}  // namespace

json export_sayplan(Store& store, const SayPlanOptions& options) {
  const Snapshot snapshot = snapshot_at(store, options.revision);
  const std::set<std::int64_t> expand = rooms_named(snapshot, options.expand);
  SayPlanGraph graph;
  for (const RoomView& room : snapshot.rooms) {
    const std::string room_id = sayplan_id(*room.room);
    const std::string pose = "pose-" + room_id;
    graph.rooms.push_back({{"id", room_id}});
    graph.poses.push_back({{"id", pose}});
    graph.link(room_id, pose);
    if (!options.collapse || expand.count(room.room->node.id) > 0) graph.add_contents(room);
  }
  if (!options.collapse) {  // what is in no room: its place is its surface, or none
    for (const SurfaceView& surface : snapshot.loose_surfaces) {
      const std::string asset = sayplan_id(*surface.surface);
      graph.assets.push_back({{"id", asset},
                              {"room", nullptr},
                              {"affordances", {"place on"}},
                              {"state", "accessible"}});
      for (const SnapshotNode* object : surface.objects) {
        graph.objects.push_back(sayplan_object(*object, "ontop_of(" + asset + ")"));
        graph.link(asset, sayplan_id(*object));
      }
    }
    for (const SnapshotNode* object : snapshot.unplaced)
      graph.objects.push_back(sayplan_object(*object, "accessible"));
  }
  return {{"nodes",
           {{"room", std::move(graph.rooms)},
            {"pose", std::move(graph.poses)},
            {"agent", json::array()},
            {"asset", std::move(graph.assets)},
            {"object", std::move(graph.objects)}}},
          {"links", std::move(graph.links)}};
}

json export_conceptgraphs(Store& store, std::int64_t revision) {
  const Snapshot snapshot = snapshot_at(store, revision);
  json objects = json::array();
  for (const auto& [id, entry] : snapshot.nodes)
    if (entry.node.layer != Layer::kRoom) objects.push_back(conceptgraphs_object(entry));
  return objects;
}

}  // namespace lost3dsg
