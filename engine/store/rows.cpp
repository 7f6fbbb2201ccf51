#include "engine/store/rows.h"

#include <chrono>
#include <stdexcept>

namespace lost3dsg::rows {

std::string node_state_columns(std::string_view alias) {
  std::string columns;
  for (const char* name : {"state", "parent_id", "label", "color", "material", "description",
                           "min_x", "min_y", "min_z", "max_x", "max_y", "max_z"}) {
    columns += (columns.empty() ? "" : ", ") + std::string(alias) + name;
  }
  return columns;
}

const std::string& node_columns() {
  static const std::string columns = "id, layer, name, " + node_state_columns("") +
                                     ", first_seen_seq, last_seen_seq, observations";
  return columns;
}

Node read_node(const Statement& row, int first) {
  Node node;
  node.id = row.column_int(first);
  node.layer = parse_layer(row.column_text(first + 1));
  node.name = row.column_optional_text(first + 2);
  node.state = parse_state(row.column_text(first + 3));
  node.parent_id = row.column_optional_int(first + 4);
  node.label = row.column_text(first + 5);
  node.color = row.column_optional_text(first + 6);
  node.material = row.column_optional_text(first + 7);
  node.description = row.column_optional_text(first + 8);
  node.box = read_box(row, first + 9);
  node.first_seen_seq = row.column_optional_int(first + 15);
  node.last_seen_seq = row.column_optional_int(first + 16);
  node.observations = row.column_int(first + 17);
  return node;
}

Box read_box(const Statement& row, int first) {
  return {
      {row.column_double(first), row.column_double(first + 1), row.column_double(first + 2)},
      {row.column_double(first + 3), row.column_double(first + 4), row.column_double(first + 5)}};
}

void bind_box(Statement& stmt, int first, const Box& box) {
  for (int axis = 0; axis < 3; ++axis) {
    stmt.bind(first + axis, box.min[axis]);
    stmt.bind(first + 3 + axis, box.max[axis]);
  }
}

void bind_state(Statement& stmt, int first, const Node& node) {
  stmt.bind(first, to_string(node.layer))
      .bind(first + 1, node.name)
      .bind(first + 2, to_string(node.state))
      .bind(first + 3, node.parent_id)
      .bind(first + 4, node.label)
      .bind(first + 5, node.color)
      .bind(first + 6, node.material)
      .bind(first + 7, node.description);
  bind_box(stmt, first + 8, node.box);
  stmt.bind(first + 14, node.first_seen_seq)
      .bind(first + 15, node.last_seen_seq)
      .bind(first + 16, node.observations);
}

nlohmann::json camera_json(const Camera& camera) {
  const Eigen::Vector3d t = camera.world_T_camera.translation();
  const Eigen::Quaterniond q(camera.world_T_camera.rotation());
  const Intrinsics& k = camera.intrinsics;
  return {{"position", {t.x(), t.y(), t.z()}},
          {"orientation", {q.x(), q.y(), q.z(), q.w()}},
          {"intrinsics",
           {{"width", k.width},
            {"height", k.height},
            {"fx", k.fx},
            {"fy", k.fy},
            {"cx", k.cx},
            {"cy", k.cy}}},
          {"range", {camera.near, camera.far}}};
}

Camera read_camera_json(std::string_view text) {
  try {
    const nlohmann::json stored = nlohmann::json::parse(text);
    const nlohmann::json& p = stored.at("position");
    const nlohmann::json& q = stored.at("orientation");
    const nlohmann::json& k = stored.at("intrinsics");
    Camera camera;
    const Eigen::Quaterniond orientation(q.at(3).get<double>(), q.at(0).get<double>(),
                                         q.at(1).get<double>(), q.at(2).get<double>());
    camera.world_T_camera =
        Eigen::Translation3d(p.at(0).get<double>(), p.at(1).get<double>(), p.at(2).get<double>()) *
        orientation.normalized();
    camera.intrinsics = {k.at("width").get<int>(), k.at("height").get<int>(),
                         k.at("fx").get<double>(), k.at("fy").get<double>(),
                         k.at("cx").get<double>(), k.at("cy").get<double>()};
    camera.near = stored.at("range").at(0).get<double>();
    camera.far = stored.at("range").at(1).get<double>();
    return camera;
  } catch (const nlohmann::json::exception& error) {
    throw std::runtime_error(std::string("revisions.camera: not a stored camera (") + error.what() +
                             ")");
  }
}

double wall_clock() {
  using namespace std::chrono;
  return duration<double>(system_clock::now().time_since_epoch()).count();
}

Layer parse_layer(std::string_view text) {
  if (text == "room") return Layer::kRoom;
  if (text == "support") return Layer::kSupport;
  return Layer::kObject;
}

NodeState parse_state(std::string_view text) {
  if (text == "uncertain") return NodeState::kUncertain;
  if (text == "removed") return NodeState::kRemoved;
  return NodeState::kPersistent;
}

Mode parse_mode(std::string_view text) {
  return text == "tracking" ? Mode::kTracking : Mode::kExploration;
}

}  // namespace lost3dsg::rows
