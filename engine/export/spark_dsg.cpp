#include "engine/export/spark_dsg.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "engine/export/scene_snapshot.h"
#include "engine/similarity/colour.h"
#include "engine/store/scene_reader.h"

namespace lost3dsg {

namespace {

using nlohmann::json;

// ---- identities and layers

constexpr int kObjectsLayer = 2, kPlacesLayer = 3, kRoomsLayer = 4;

//! A NodeSymbol: the category character in the top 8 bits, the index in the other 56.
std::uint64_t symbol(char category, std::int64_t index) {
  return (static_cast<std::uint64_t>(static_cast<unsigned char>(category)) << 56) |
         static_cast<std::uint64_t>(index);
}

//! "O(12)": how spark_dsg prints a NodeSymbol.
std::string symbol_text(std::uint64_t id) {
  const auto category = static_cast<char>(id >> 56);
  const std::uint64_t index = id & ((std::uint64_t{1} << 56) - 1);
  if (category < 'A' || category > 'z') return std::to_string(id);
  return std::string(1, category) + "(" + std::to_string(index) + ")";
}

std::uint64_t node_symbol(const Node& node) {
  return symbol(node.layer == Layer::kRoom ? 'R' : 'O', node.id);
}

const char* layer_word(Layer layer) { return to_string(layer); }

// ---- export

json point(const Eigen::Vector3d& p) { return json::array({p.x(), p.y(), p.z()}); }

json identity_rotation() { return {{"w", 1.0}, {"x", 0.0}, {"y", 0.0}, {"z", 0.0}}; }

//! The colour a name stands for, 0-255; transparent black when the name is unknown.
json rgba(const std::optional<std::string>& name) {
  const std::optional<Rgb> rgb = name ? colour_name(*name) : std::nullopt;
  if (!rgb) return {{"r", 0}, {"g", 0}, {"b", 0}, {"a", 0}};
  const std::array<std::uint8_t, 3> bytes = to_bytes(*rgb);
  return {{"r", bytes[0]}, {"g", bytes[1]}, {"b", bytes[2]}, {"a", 255}};
}

//! What spark_dsg has no field for, kept in the node's metadata.
json lost3dsg_metadata(const SnapshotNode& entry) {
  const Node& node = entry.node;
  auto text = [](const std::optional<std::string>& t) { return t ? json(*t) : json(); };
  auto number = [](const std::optional<std::int64_t>& n) { return n ? json(*n) : json(); };
  return {{"id", node.id},
          {"layer", layer_word(node.layer)},
          {"label", node.label},
          {"name", text(node.name)},
          {"color", text(node.color)},
          {"material", text(node.material)},
          {"description", text(node.description)},
          {"state", to_string(node.state)},
          {"min", point(node.box.min)},
          {"max", point(node.box.max)},
          {"first_seen_seq", number(node.first_seen_seq)},
          {"last_seen_seq", number(node.last_seen_seq)},
          {"observations", node.observations}};
}

json node_attributes(const SnapshotNode& entry, std::uint32_t semantic_label) {
  const Node& node = entry.node;
  const Eigen::Vector3d centre = (node.box.min + node.box.max) / 2;
  const auto seen_ns =
      entry.last_seen ? static_cast<std::uint64_t>(std::llround(entry.last_seen->stamp * 1e9)) : 0;
  json attributes = {
      {"type", node.layer == Layer::kRoom ? "RoomNodeAttributes" : "ObjectNodeAttributes"},
      {"position", point(centre)},
      {"last_update_time_ns", seen_ns},
      {"is_active", false},
      {"is_predicted", false},
      {"name", node.layer == Layer::kRoom ? entry.display() : node.label},
      {"color", rgba(node.color)},
      {"bounding_box",
       {{"type", "AABB"},
        {"dimensions", point(node.box.max - node.box.min)},
        {"world_P_center", point(centre)},
        {"world_R_center", identity_rotation()}}},
      {"semantic_label", semantic_label},
      {"semantic_feature", {{"rows", 0}, {"cols", 0}, {"data", json::array()}}},
      {"metadata", {{"lost3dsg", lost3dsg_metadata(entry)}}}};
  if (node.layer == Layer::kRoom) {
    attributes["semantic_class_probabilities"] = json::object();
  } else {
    attributes["mesh_connections"] = json::array();
    attributes["registered"] = false;
    attributes["world_R_object"] = identity_rotation();
  }
  return attributes;
}

json edge(const Node& parent, const Node& child) {
  return {{"source", node_symbol(parent)},
          {"target", node_symbol(child)},
          {"info",
           {{"type", "EdgeAttributes"},
            {"weighted", false},
            {"weight", 1.0},
            {"metadata", json::object()}}}};
}

//! Each layer's labels, in alphabetical order: their index is the semantic_label.
std::map<int, std::map<std::string, std::uint32_t>> label_spaces(const Snapshot& snapshot) {
  std::map<int, std::map<std::string, std::uint32_t>> spaces;
  for (const auto& [id, entry] : snapshot.nodes) {
    const int layer = entry.node.layer == Layer::kRoom ? kRoomsLayer : kObjectsLayer;
    spaces[layer][entry.node.label] = 0;
  }
  for (auto& [layer, labels] : spaces) {
    std::uint32_t next = 0;
    for (auto& [label, index] : labels) index = next++;
  }
  return spaces;
}

// ---- import: reading members with messages that name them

//! A whole number >= 0, however the JSON reader stored it.
bool is_unsigned(const json& value) {
  return value.is_number_unsigned() ||
         (value.is_number_integer() && value.get<std::int64_t>() >= 0);
}

[[noreturn]] void refuse(const std::string& where, const std::string& what) {
  throw SparkDsgError(where + ": " + what);
}

const json& member(const json& object, const std::string& key, const std::string& where) {
  if (!object.is_object() || !object.contains(key)) refuse(where, "no member \"" + key + "\"");
  return object[key];
}

std::uint64_t unsigned_member(const json& object, const std::string& key,
                              const std::string& where) {
  const json& value = member(object, key, where);
  if (!is_unsigned(value)) refuse(where + "." + key, value.dump() + " is not an unsigned integer");
  return value.get<std::uint64_t>();
}

Eigen::Vector3d vector_member(const json& object, const std::string& key,
                              const std::string& where) {
  const json& value = member(object, key, where);
  if (!value.is_array() || value.size() != 3)
    refuse(where + "." + key, value.dump() + " is not [x, y, z]");
  Eigen::Vector3d v;
  for (int axis = 0; axis < 3; ++axis) {
    if (!value[axis].is_number() || !std::isfinite(value[axis].get<double>()))
      refuse(where + "." + key, value.dump() + " is not [x, y, z] of finite numbers");
    v[axis] = value[axis].get<double>();
  }
  return v;
}

//! The axis-aligned box of a bounding_box: 1.0.3 and later (dimensions about world_P_center,
//! rotated by world_R_center for RAABB and OBB), or min and max before.
Box read_box(const json& attributes, const std::string& where) {
  const json* meta = nullptr;
  if (attributes.contains("metadata") && attributes["metadata"].contains("lost3dsg"))
    meta = &attributes["metadata"]["lost3dsg"];
  if (meta != nullptr && meta->contains("min") && meta->contains("max"))  // ours: exact
    return Box{vector_member(*meta, "min", where + ".metadata.lost3dsg"),
               vector_member(*meta, "max", where + ".metadata.lost3dsg")};
  const std::string at = where + ".bounding_box";
  const json& box = attributes.value("bounding_box", json::object());
  if (box.contains("min")) return Box{vector_member(box, "min", at), vector_member(box, "max", at)};
  if (box.value("type", "INVALID") == "INVALID" || !box.contains("dimensions")) {
    const Eigen::Vector3d p = vector_member(attributes, "position", where);
    return Box{p, p};
  }
  const Eigen::Vector3d half = vector_member(box, "dimensions", at).cwiseAbs() / 2;
  const Eigen::Vector3d centre = vector_member(box, "world_P_center", at);
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  if (box.contains("world_R_center") && box.value("type", "AABB") != "AABB") {
    const json& q = box["world_R_center"];
    rotation = Eigen::Quaterniond(q.value("w", 1.0), q.value("x", 0.0), q.value("y", 0.0),
                                  q.value("z", 0.0))
                   .normalized()
                   .toRotationMatrix();
  }
  const Eigen::Vector3d reach = rotation.cwiseAbs() * half;
  return Box{centre - reach, centre + reach};
}

std::optional<std::string> optional_text(const json* meta, const char* key) {
  if (meta == nullptr || !meta->contains(key) || !(*meta)[key].is_string()) return std::nullopt;
  return (*meta)[key].get<std::string>();
}

//! The (layer, partition) of a layer name: from layer_names when the file has them (resolve
//! layers by name, not number), else spark_dsg's default.
std::pair<int, int> layer_key(const json& file, const std::string& name, int fallback) {
  if (!file.contains("layer_names") || !file["layer_names"].contains(name)) return {fallback, 0};
  const json& key = file["layer_names"][name];
  if (key.is_number_integer()) return {key.get<int>(), 0};
  return {key.value("layer", fallback), key.value("partition", 0)};
}

//! The label names of the file's labelspaces, "_l<layer>p<partition>" -> semantic_label ->
//! name, as an object of names or a list of [label, name] pairs.
std::map<std::string, std::map<std::uint64_t, std::string>> label_names(const json& file) {
  std::map<std::string, std::map<std::uint64_t, std::string>> spaces;
  const json metadata = file.value("metadata", json::object());
  if (!metadata.is_object() || !metadata.contains("labelspaces")) return spaces;
  for (const auto& [space, labels] : metadata["labelspaces"].items()) {
    if (labels.is_object()) {
      for (const auto& [label, name] : labels.items())
        if (name.is_string() && !label.empty() &&
            std::all_of(label.begin(), label.end(), ::isdigit))
          spaces[space][std::stoull(label)] = name.get<std::string>();
    } else if (labels.is_array()) {
      for (const json& pair : labels)
        if (pair.is_array() && pair.size() == 2 && is_unsigned(pair[0]) && pair[1].is_string())
          spaces[space][pair[0].get<std::uint64_t>()] = pair[1].get<std::string>();
    }
  }
  return spaces;
}

//! The file's version, "1.0.0" without a header; SparkDsgError unless its major version is 1.
std::string read_version(const json& file) {
  if (!file.contains("SPARK_DSG_header")) return "1.0.0";
  const std::string where = "SPARK_DSG_header.version";
  const json& version = member(file["SPARK_DSG_header"], "version", "SPARK_DSG_header");
  std::string text = std::to_string(unsigned_member(version, "major", where)) + "." +
                     std::to_string(unsigned_member(version, "minor", where)) + "." +
                     std::to_string(unsigned_member(version, "patch", where));
  if (version["major"] != 1) refuse(where, text + ": only spark_dsg 1.x files are read");
  return text;
}

enum class Kind { kRoom, kSurface, kObject, kPlace, kOther };

//! A node of the file, as read so far.
struct FileNode {
  std::uint64_t id = 0;
  Kind kind = Kind::kOther;
  std::string where;  //!< "nodes[3]"
  ImportedNode imported;
};

struct Layers {
  std::pair<int, int> rooms, objects, places;
  std::map<std::string, std::map<std::uint64_t, std::string>> names;  //!< labelspaces
};

//! The node's label: ours, else its labelspace's name for its semantic_label, else its name.
std::string read_label(const json& attributes, const json* meta, const std::string& space,
                       const Layers& layers, Kind kind) {
  if (auto label = optional_text(meta, "label")) return *label;
  auto names = layers.names.find(space);
  if (names != layers.names.end() && attributes.contains("semantic_label") &&
      is_unsigned(attributes["semantic_label"])) {
    auto name = names->second.find(attributes["semantic_label"].get<std::uint64_t>());
    if (name != names->second.end()) return name->second;
  }
  if (auto name = optional_text(&attributes, "name"); name && !name->empty()) return *name;
  return kind == Kind::kRoom ? "room" : "object";
}

FileNode read_node(const json& entry, std::size_t index, const Layers& layers) {
  FileNode file_node;
  file_node.where = "nodes[" + std::to_string(index) + "]";
  const std::string& where = file_node.where;
  file_node.id = unsigned_member(entry, "id", where);
  const json& layer = member(entry, "layer", where);
  if (!layer.is_number_integer()) refuse(where + ".layer", layer.dump() + " is not an integer");
  const std::pair<int, int> key{layer.get<int>(), entry.value("partition", 0)};
  const json& attributes = member(entry, "attributes", where);
  if (!attributes.is_object()) refuse(where + ".attributes", "not an object");
  const json* meta = nullptr;
  if (attributes.contains("metadata") && attributes["metadata"].is_object() &&
      attributes["metadata"].contains("lost3dsg"))
    meta = &attributes["metadata"]["lost3dsg"];
  if (key == layers.rooms) {
    file_node.kind = Kind::kRoom;
  } else if (key == layers.objects) {
    file_node.kind =
        optional_text(meta, "layer") == std::string("support") ? Kind::kSurface : Kind::kObject;
  } else {
    file_node.kind = key == layers.places ? Kind::kPlace : Kind::kOther;
    return file_node;
  }
  Node& node = file_node.imported.node;
  file_node.imported.symbol = file_node.id;
  node.layer = file_node.kind == Kind::kRoom      ? Layer::kRoom
               : file_node.kind == Kind::kSurface ? Layer::kSupport
                                                  : Layer::kObject;
  const std::string space = "_l" + std::to_string(key.first) + "p" + std::to_string(key.second);
  node.label = read_label(attributes, meta, space, layers, file_node.kind);
  node.name = optional_text(meta, "name");
  if (!node.name && node.layer == Layer::kRoom) {
    auto name = optional_text(&attributes, "name");
    node.name = name && !name->empty() ? *name : "room " + symbol_text(file_node.id);
  }
  node.color = optional_text(meta, "color");
  node.material = optional_text(meta, "material");
  node.description = optional_text(meta, "description");
  if (optional_text(meta, "state") == std::string("uncertain")) node.state = NodeState::kUncertain;
  node.box = read_box(attributes, where + ".attributes");
  return file_node;
}

//! The parent of each room, surface and object, by index into `nodes`: a surface's room; an
//! object's surface, else its room, else the room of a place it hangs from (Hydra); else the
//! room whose box holds its centre.
void find_parents(std::vector<FileNode>& nodes, const std::vector<std::set<std::size_t>>& links) {
  auto linked = [&](std::size_t i, Kind kind) -> std::optional<std::size_t> {
    for (std::size_t j : links[i])
      if (nodes[j].kind == kind) return j;
    return std::nullopt;
  };
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const Kind kind = nodes[i].kind;
    if (kind != Kind::kSurface && kind != Kind::kObject) continue;
    std::optional<std::size_t> parent =
        kind == Kind::kObject ? linked(i, Kind::kSurface) : std::nullopt;
    if (!parent) parent = linked(i, Kind::kRoom);
    for (std::size_t j : links[i]) {
      if (parent) break;
      if (nodes[j].kind == Kind::kPlace) parent = linked(j, Kind::kRoom);
    }
    const Box& box = nodes[i].imported.node.box;
    const Eigen::Vector3d centre = (box.min + box.max) / 2;
    for (std::size_t j = 0; j < nodes.size() && !parent; ++j) {
      const Box& room = nodes[j].imported.node.box;
      if (nodes[j].kind == Kind::kRoom && (centre.array() >= room.min.array()).all() &&
          (centre.array() <= room.max.array()).all())
        parent = j;
    }
    nodes[i].imported.parent = parent;
  }
}

//! Every edge's two ends as indices into `nodes`; SparkDsgError for an end no node has.
std::vector<std::set<std::size_t>> read_edges(const json& edges,
                                              const std::vector<FileNode>& nodes) {
  std::map<std::uint64_t, std::size_t> index_of;
  for (std::size_t i = 0; i < nodes.size(); ++i) index_of[nodes[i].id] = i;
  std::vector<std::set<std::size_t>> links(nodes.size());
  for (std::size_t e = 0; e < edges.size(); ++e) {
    const std::string where = "edges[" + std::to_string(e) + "]";
    std::size_t ends[2];
    for (int k = 0; k < 2; ++k) {
      const char* key = k == 0 ? "source" : "target";
      const std::uint64_t id = unsigned_member(edges[e], key, where);
      auto it = index_of.find(id);
      if (it == index_of.end()) refuse(where + "." + key, symbol_text(id) + ": no such node");
      ends[k] = it->second;
    }
    links[ends[0]].insert(ends[1]);
    links[ends[1]].insert(ends[0]);
  }
  return links;
}

}  // namespace

json export_spark_dsg(Store& store, std::int64_t revision) {
  const Snapshot snapshot = snapshot_at(store, revision);
  const auto spaces = label_spaces(snapshot);
  json nodes = json::array(), edges = json::array();
  for (const auto& [id, entry] : snapshot.nodes) {
    const Node& node = entry.node;
    const int layer = node.layer == Layer::kRoom ? kRoomsLayer : kObjectsLayer;
    nodes.push_back({{"id", node_symbol(node)},
                     {"layer", layer},
                     {"partition", 0},
                     {"attributes", node_attributes(entry, spaces.at(layer).at(node.label))}});
    if (!node.parent_id) continue;
    auto parent = snapshot.nodes.find(*node.parent_id);
    if (parent != snapshot.nodes.end()) edges.push_back(edge(parent->second.node, node));
  }
  json labelspaces = json::object();
  for (const auto& [layer, labels] : spaces) {
    json names = json::object();
    for (const auto& [label, index] : labels) names[std::to_string(index)] = label;
    labelspaces["_l" + std::to_string(layer) + "p0"] = std::move(names);
  }
  return {
      {"SPARK_DSG_header",
       {{"project_name", "main"}, {"version", {{"major", 1}, {"minor", 1}, {"patch", 3}}}}},
      {"directed", false},
      {"multigraph", false},
      {"nodes", std::move(nodes)},
      {"edges", std::move(edges)},
      {"layer_keys",
       {{{"layer", kObjectsLayer}, {"partition", 0}}, {{"layer", kRoomsLayer}, {"partition", 0}}}},
      {"layer_names",
       {{"OBJECTS", {{"layer", kObjectsLayer}, {"partition", 0}}},
        {"ROOMS", {{"layer", kRoomsLayer}, {"partition", 0}}}}},
      {"metadata",
       {{"labelspaces", std::move(labelspaces)},
        {"lost3dsg",
         {{"format", "lost3dsg.spark_dsg/1"},
          {"revision", revision},
          {"seq", snapshot.frame ? json(snapshot.frame->seq) : json()},
          {"stamp", snapshot.frame ? json(snapshot.frame->stamp) : json()}}}}}};
}

ImportedGraph parse_spark_dsg(const json& file) {
  if (!file.is_object()) refuse("the file", "not a JSON object, so not a spark_dsg graph");
  const json& nodes = member(file, "nodes", "the file (not a spark_dsg graph)");
  const json& edges = member(file, "edges", "the file (not a spark_dsg graph)");
  if (!nodes.is_array()) refuse("nodes", "not an array");
  if (!edges.is_array()) refuse("edges", "not an array");
  ImportedGraph graph;
  graph.version = read_version(file);
  const Layers layers{layer_key(file, "ROOMS", kRoomsLayer),
                      layer_key(file, "OBJECTS", kObjectsLayer),
                      layer_key(file, "PLACES", kPlacesLayer), label_names(file)};
  std::vector<FileNode> read;
  std::set<std::uint64_t> ids;
  std::map<std::string, std::size_t> others;  // skipped nodes by layer
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    read.push_back(read_node(nodes[i], i, layers));
    if (!ids.insert(read.back().id).second)
      refuse(read.back().where + ".id", symbol_text(read.back().id) + " is there twice");
    if (read.back().kind == Kind::kPlace || read.back().kind == Kind::kOther)
      ++others["layer " + nodes[i]["layer"].dump()];
  }
  find_parents(read, read_edges(edges, read));
  std::map<std::size_t, std::size_t> position;  // index in `read` -> index in graph.nodes
  std::set<std::string> room_names;
  for (Kind kind : {Kind::kRoom, Kind::kSurface, Kind::kObject}) {
    for (std::size_t i = 0; i < read.size(); ++i) {
      if (read[i].kind != kind) continue;
      ImportedNode node = read[i].imported;
      if (kind == Kind::kRoom && !room_names.insert(*node.node.name).second)
        node.node.name = *node.node.name + " " + symbol_text(read[i].id);
      if (node.parent) node.parent = position.at(*node.parent);
      position[i] = graph.nodes.size();
      graph.nodes.push_back(std::move(node));
    }
  }
  for (const auto& [layer, count] : others)
    graph.skipped.push_back(std::to_string(count) + " nodes of " + layer);
  if (graph.nodes.empty()) refuse("nodes", "no room, surface or object to import");
  return graph;
}

std::int64_t import_spark_dsg(Store& store, const ImportedGraph& graph, const std::string& reason) {
  std::set<std::pair<Layer, std::string>> names;
  for (const Node& node : SceneReader(store).all_nodes())
    if (node.name) names.insert({node.layer, *node.name});
  for (const ImportedNode& imported : graph.nodes) {
    const Node& node = imported.node;
    if (node.name && names.count({node.layer, *node.name}))
      throw SparkDsgError(std::string(layer_word(node.layer)) + " \"" + *node.name + "\" (" +
                          symbol_text(imported.symbol) + ") is already in the database");
  }
  RevisionInfo info;
  info.kind = "map";
  RevisionWriter writer(store, info);
  std::vector<std::int64_t> ids;
  for (const ImportedNode& imported : graph.nodes) {
    Node node = imported.node;
    if (imported.parent) node.parent_id = ids.at(*imported.parent);
    writer.spawn(node, {EventKind::kMap,
                        reason,
                        std::nullopt,
                        {{"spark_dsg_id", imported.symbol},
                         {"spark_dsg_node", symbol_text(imported.symbol)}}});
    ids.push_back(node.id);
  }
  writer.commit();
  return writer.revision();
}

}  // namespace lost3dsg
