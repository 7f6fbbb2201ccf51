#include "engine/scene_export.h"

#include <map>

namespace lost3dsg {

namespace {

using nlohmann::json;

struct VersionRow {
  std::int64_t id;
  std::string layer;
  json name;
  std::string state;
  std::optional<std::int64_t> parent_id;
  json object;  // the OBJECT of the spec, without "objects"/"surfaces"
};

json optional_text(const Statement& row, int column) {
  auto text = row.column_optional_text(column);
  return text ? json(*text) : json();
}

json optional_int(const Statement& row, int column) {
  auto value = row.column_optional_int(column);
  return value ? json(*value) : json();
}

std::vector<VersionRow> load_versions(Store& store, std::int64_t revision) {
  auto stmt = store.db().prepare(
      "SELECT v.node_id, n.layer, n.name, v.state, v.parent_id, v.label, v.color, v.material, "
      "v.description, v.min_x, v.min_y, v.min_z, v.max_x, v.max_y, v.max_z, v.first_seen_seq, "
      "v.last_seen_seq, v.observations "
      "FROM node_versions v JOIN nodes n ON n.id = v.node_id "
      "WHERE v.rev_to > ?1 AND v.rev_from <= ?1 ORDER BY v.node_id");
  stmt.bind(1, revision);
  std::vector<VersionRow> rows;
  while (stmt.step()) {
    VersionRow row{stmt.column_int(0), stmt.column_text(1), optional_text(stmt, 2),
                   stmt.column_text(3), stmt.column_optional_int(4), json::object()};
    json& object = row.object;
    object["id"] = row.id;
    object["label"] = stmt.column_text(5);
    object["color"] = optional_text(stmt, 6);
    object["material"] = optional_text(stmt, 7);
    object["description"] = optional_text(stmt, 8);
    object["min"] = {stmt.column_double(9), stmt.column_double(10), stmt.column_double(11)};
    object["max"] = {stmt.column_double(12), stmt.column_double(13), stmt.column_double(14)};
    object["state"] = row.state;
    object["first_seen_seq"] = optional_int(stmt, 15);
    object["last_seen_seq"] = optional_int(stmt, 16);
    object["observations"] = stmt.column_int(17);
    rows.push_back(std::move(row));
  }
  return rows;
}

std::map<std::int64_t, json> load_provenance(Store& store, std::int64_t revision) {
  auto stmt = store.db().prepare(
      "SELECT o.node_id, r.seq, o.det_index FROM observations o JOIN revisions r ON r.rev = o.rev "
      "WHERE o.rev <= ?1 AND o.node_id IS NOT NULL ORDER BY o.rev, o.det_index");
  stmt.bind(1, revision);
  std::map<std::int64_t, json> provenance;
  while (stmt.step()) {
    json& list = provenance[stmt.column_int(0)];
    if (list.is_null()) list = json::array();
    list.push_back({stmt.column_int(1), stmt.column_int(2)});
  }
  return provenance;
}

}  // namespace

json export_scene(Store& store, const ExportOptions& options) {
  const std::int64_t revision = options.revision;
  json scene = {{"format", "lost3dsg.scene/1"}, {"revision", revision}, {"seq", nullptr},
                {"stamp", nullptr}};
  auto frame = store.db().prepare(
      "SELECT seq, stamp FROM revisions WHERE kind = 'frame' AND rev <= ?1 ORDER BY rev DESC "
      "LIMIT 1");
  frame.bind(1, revision);
  if (frame.step()) {
    scene["seq"] = frame.column_int(0);
    scene["stamp"] = frame.column_double(1);
  }

  std::vector<VersionRow> rows = load_versions(store, revision);
  if (options.provenance) {
    std::map<std::int64_t, json> provenance = load_provenance(store, revision);
    for (VersionRow& row : rows) {
      if (row.layer == "room") continue;
      auto it = provenance.find(row.id);
      row.object["provenance"] = it == provenance.end() ? json::array() : it->second;
    }
  }

  // Index the persistent rooms and surfaces, then hang every node under its parent.
  std::map<std::int64_t, json> rooms, surfaces;
  for (const VersionRow& row : rows) {
    if (row.layer == "room") {
      rooms[row.id] = {{"name", row.name}, {"id", row.id}, {"min", row.object["min"]},
                       {"max", row.object["max"]}, {"surfaces", json::array()},
                       {"objects", json::array()}};
    } else if (row.layer == "support" && row.state == "persistent") {
      surfaces[row.id] = row.object;
      if (!row.name.is_null()) surfaces[row.id]["name"] = row.name;
      surfaces[row.id]["objects"] = json::array();
    }
  }
  json uncertain = json::array(), unplaced = json::array(), loose_surfaces = json::array();
  for (const VersionRow& row : rows) {
    if (row.layer == "room") continue;
    if (row.state == "uncertain") {
      uncertain.push_back(row.object);
    } else if (row.layer == "object") {
      if (row.parent_id && surfaces.count(*row.parent_id)) {
        surfaces[*row.parent_id]["objects"].push_back(row.object);
      } else if (row.parent_id && rooms.count(*row.parent_id)) {
        rooms[*row.parent_id]["objects"].push_back(row.object);
      } else {
        unplaced.push_back(row.object);
      }
    }
  }
  for (const VersionRow& row : rows) {
    if (row.layer != "support" || row.state != "persistent") continue;
    if (row.parent_id && rooms.count(*row.parent_id)) {
      rooms[*row.parent_id]["surfaces"].push_back(surfaces[row.id]);
    } else {
      loose_surfaces.push_back(surfaces[row.id]);
    }
  }
  scene["rooms"] = json::array();
  for (auto& [id, room] : rooms) scene["rooms"].push_back(std::move(room));
  scene["surfaces"] = std::move(loose_surfaces);
  scene["unplaced"] = std::move(unplaced);
  scene["uncertain"] = std::move(uncertain);
  return scene;
}

}  // namespace lost3dsg
