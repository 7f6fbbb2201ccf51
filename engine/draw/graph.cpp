// engine/draw/graph.cpp: the hierarchy as Graphviz DOT (scene_drawing.h, scene_dot): statements in
// a fixed order, one per line, every text a quoted DOT string.
#include <cstdio>
#include <set>

#include "engine/base/text.h"
#include "engine/draw/drawn_scene.h"
#include "engine/draw/scene_drawing.h"

namespace lost3dsg {

namespace {

using draw::DrawnScene;
using Rgb8 = std::array<std::uint8_t, 3>;

//! `text` as the inside of a DOT quoted string: a byte that is not UTF-8 becomes U+FFFD
//! (Graphviz refuses them), control characters become visible (text::printable), '"' and '\' are
//! escaped.
std::string escaped(std::string_view text) {
  std::string utf8;
  for (std::size_t i = 0; i < text.size();) {
    const std::size_t length = text::utf8_length(text, i);
    utf8 += length == 0 ? std::string_view("\xEF\xBF\xBD") : text.substr(i, length);
    i += std::max<std::size_t>(length, 1);
  }
  std::string out;
  for (char c : text::printable(utf8)) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out;
}

//! A quoted DOT label of `lines`, joined by DOT's line break.
std::string label_of(const std::vector<std::string>& lines) {
  std::string label = "\"";
  for (std::size_t i = 0; i < lines.size(); ++i) label += (i == 0 ? "" : "\\n") + escaped(lines[i]);
  return label + "\"";
}

std::string hex(const Rgb8& colour) {
  char text[8];
  std::snprintf(text, sizeof text, "#%02x%02x%02x", colour[0], colour[1], colour[2]);
  return text;
}

std::string node_name(std::int64_t id) { return "n" + std::to_string(id); }

//! What the changes since the earlier scene say of a node.
enum class Change { kNone, kAdded, kMoved, kRemoved };

const char* layer_word(Layer layer) {
  return layer == Layer::kRoom ? "room" : layer == Layer::kSupport ? "surface" : "object";
}

//! One node statement: its name, label (name, kind and id, an object's colour and material) and
//! look (rooms and surfaces in the map's fills, objects in their colour, uncertain ones dashed;
//! a change in the map's colour of that change).
std::string node_statement(const Node& node, const std::string& display, Change change) {
  const bool uncertain = node.state == NodeState::kUncertain;
  std::vector<std::string> lines = {display + (uncertain ? " ?" : ""),
                                    std::string(layer_word(node.layer)) + " #" +
                                        std::to_string(node.id) + (uncertain ? ", uncertain" : "")};
  if (node.layer == Layer::kObject && (node.color || node.material)) {
    lines.push_back(node.color.value_or("") + (node.color && node.material ? ", " : "") +
                    node.material.value_or(""));
  }
  static const char* const kChangeWords[] = {"", "added", "moved", "removed"};
  if (change != Change::kNone) lines.emplace_back(kChangeWords[static_cast<int>(change)]);
  Rgb8 fill = map_colours::kBackground;
  if (node.layer == Layer::kRoom) fill = map_colours::kRoomFill;
  if (node.layer == Layer::kSupport) fill = map_colours::kSurfaceFill;
  if (node.layer == Layer::kObject) fill = draw::node_colour(node);
  const double luma = 0.299 * fill[0] + 0.587 * fill[1] + 0.114 * fill[2];
  const bool dashed = uncertain || change == Change::kRemoved;
  std::string style = node.layer == Layer::kObject ? "rounded," : "";
  style += dashed ? "dashed" : "filled";
  std::string statement = "  " + node_name(node.id) + " [label=" + label_of(lines) +
                          ", shape=" + (node.layer == Layer::kRoom ? "tab" : "box") + ", style=\"" +
                          style + "\"";
  if (!dashed) {
    statement += ", fillcolor=\"" + hex(fill) + "\"";
    if (luma < 128) statement += ", fontcolor=\"#ffffff\"";
  }
  if (uncertain) statement += ", color=\"" + hex(map_colours::kUncertain) + "\"";
  static const Rgb8 kChangeColours[] = {map_colours::kInk, map_colours::kAdded, map_colours::kMoved,
                                        map_colours::kRemoved};
  if (change != Change::kNone) {
    statement += ", color=\"" + hex(kChangeColours[static_cast<int>(change)]) + "\", penwidth=3";
  }
  return statement + "];\n";
}

std::string edge(std::int64_t from, std::int64_t to, const std::string& look = "") {
  return "  " + node_name(from) + " -> " + node_name(to) + (look.empty() ? "" : " [" + look + "]") +
         ";\n";
}

//! The nodes alive now in the graph's order: each room, its surfaces each followed by their
//! objects, the objects on its floor; then the surfaces in no room and their objects; then the
//! objects in no room. With the hierarchy's edges, in the same order.
void write_hierarchy(const Snapshot& now, const std::set<std::int64_t>& added,
                     const std::set<std::int64_t>& moved, std::string& nodes, std::string& edges) {
  auto add = [&](const SnapshotNode* entry, const SnapshotNode* parent) {
    const std::int64_t id = entry->node.id;
    const Change change = added.count(id)   ? Change::kAdded
                          : moved.count(id) ? Change::kMoved
                                            : Change::kNone;
    nodes += node_statement(entry->node, entry->display(), change);
    if (parent != nullptr) edges += edge(parent->node.id, id);
  };
  auto add_surface = [&](const SurfaceView& surface, const SnapshotNode* room) {
    add(surface.surface, room);
    for (const SnapshotNode* object : surface.objects) add(object, surface.surface);
  };
  for (const RoomView& room : now.rooms) {
    add(room.room, nullptr);
    for (const SurfaceView& surface : room.surfaces) add_surface(surface, room.room);
    for (const SnapshotNode* object : room.objects) add(object, room.room);
  }
  for (const SurfaceView& surface : now.loose_surfaces) add_surface(surface, nullptr);
  for (const SnapshotNode* object : now.unplaced) add(object, nullptr);
}

//! The removed nodes, as they were, each with a dashed edge from its parent then (when that is
//! in the graph); and for each node that changed parent, a dashed edge from the old parent.
void write_changes(const DrawnScene& scene, std::string& nodes, std::string& edges) {
  const Snapshot& then = *scene.then;
  // A node alive then is in the graph: alive now, or drawn as removed.
  auto in_graph = [&](const std::optional<std::int64_t>& id) {
    return id && then.nodes.count(*id) != 0;
  };
  for (std::int64_t id : scene.changes.moved) {
    const std::optional<std::int64_t>& parent = then.nodes.at(id).node.parent_id;
    if (parent != scene.now.nodes.at(id).node.parent_id && in_graph(parent)) {
      edges +=
          edge(*parent, id,
               "style=dashed, color=\"" + hex(map_colours::kMoved) + "\", label=\"moved from\"");
    }
  }
  for (std::int64_t id : scene.changes.removed) {
    const SnapshotNode& entry = then.nodes.at(id);
    nodes += node_statement(entry.node, entry.display(), Change::kRemoved);
    if (in_graph(entry.node.parent_id)) {
      edges += edge(*entry.node.parent_id, id,
                    "style=dashed, color=\"" + hex(map_colours::kRemoved) + "\"");
    }
  }
}

}  // namespace

std::string scene_dot(Store& store, const DrawOptions& options) {
  const DrawnScene scene = draw::read_drawn_scene(store, options, /*with_cameras=*/false);
  const std::string counts = scene.empty() ? "empty scene" : draw::scene_counts(scene.now);
  std::string dot = "digraph scene {\n  graph [label=" +
                    label_of({"lost3dsg scene graph: " + draw::scene_title(scene), counts}) +
                    ", labelloc=t, rankdir=LR, fontname=\"Helvetica\"];\n";
  dot += "  node [fontname=\"Helvetica\", fontsize=10];\n  edge [color=\"" +
         hex(map_colours::kRoomOutline) + "\"];\n";
  const std::set<std::int64_t> added(scene.changes.added.begin(), scene.changes.added.end());
  const std::set<std::int64_t> moved(scene.changes.moved.begin(), scene.changes.moved.end());
  std::string nodes, edges;
  write_hierarchy(scene.now, added, moved, nodes, edges);
  if (scene.then) write_changes(scene, nodes, edges);
  return dot + nodes + edges + "}\n";
}

}  // namespace lost3dsg
