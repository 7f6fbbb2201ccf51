#include "engine/scene_update.h"

#include <algorithm>
#include <cctype>
#include <limits>
#include <sstream>

#include "engine/hierarchy.h"
#include "engine/scene_graph.h"

namespace lost3dsg {

namespace {

struct SourceState {
  std::optional<std::int64_t> last_seq;
  Mode mode = Mode::kExploration;  // a new database starts in exploration
};

SourceState load_source(Store& store, const std::string& source) {
  auto stmt = store.db().prepare("SELECT last_seq, mode FROM sources WHERE source = ?1");
  stmt.bind(1, source);
  SourceState state;
  if (stmt.step()) {
    state.last_seq = stmt.column_optional_int(0);
    state.mode = stmt.column_text(1) == "tracking" ? Mode::kTracking : Mode::kExploration;
  }
  return state;
}

void save_source(Store& store, const std::string& source, const SourceState& state) {
  auto stmt = store.db().prepare(
      "INSERT INTO sources (source, last_seq, mode) VALUES (?1, ?2, ?3) "
      "ON CONFLICT (source) DO UPDATE SET last_seq = excluded.last_seq, mode = excluded.mode");
  stmt.bind(1, source).bind(2, state.last_seq).bind(3, to_string(state.mode)).run();
}

std::string lower(std::string text) {
  for (char& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return text;
}

Layer layer_of(const Detection& detection, const UpdateConfig& config) {
  if (detection.layer) return *detection.layer;
  const auto& labels = config.support_labels;
  return std::find(labels.begin(), labels.end(), lower(detection.label)) != labels.end()
             ? Layer::kSupport
             : Layer::kObject;
}

nlohmann::json to_json(const Box& box) {
  return {{"min", {box.min.x(), box.min.y(), box.min.z()}},
          {"max", {box.max.x(), box.max.y(), box.max.z()}}};
}

nlohmann::json camera_json(const Camera& camera) {
  Eigen::Vector3d t = camera.world_T_camera.translation();
  Eigen::Quaterniond q(camera.world_T_camera.rotation());
  const Intrinsics& k = camera.intrinsics;
  return {{"position", {t.x(), t.y(), t.z()}},
          {"orientation", {q.x(), q.y(), q.z(), q.w()}},
          {"intrinsics",
           {{"width", k.width}, {"height", k.height}, {"fx", k.fx}, {"fy", k.fy},
            {"cx", k.cx}, {"cy", k.cy}}},
          {"range", {camera.near, camera.far}}};
}

std::string format_metres(double value) {
  std::ostringstream out;
  out.precision(2);
  out << std::fixed << value << " m";
  return out.str();
}

// PLACEHOLDER ASSOCIATION RULE, replaced by the Scene Update Module (LSF, tracking, pruning):
// a detection belongs to the nearest live node of the same layer with the same label
// (case-insensitive) whose box centre lies within placeholder_match_distance and that no
// earlier detection of this frame took. Returns the index into `live`.
std::optional<std::size_t> placeholder_match(const Detection& detection, Layer layer,
                                             const std::vector<Node>& live,
                                             const std::vector<bool>& taken,
                                             const UpdateConfig& config, double& distance) {
  std::optional<std::size_t> best;
  distance = std::numeric_limits<double>::infinity();
  const std::string label = lower(detection.label);
  for (std::size_t i = 0; i < live.size(); ++i) {
    const Node& node = live[i];
    if (taken[i] || node.layer != layer || node.name || lower(node.label) != label) continue;
    double d = (node.box.center() - detection.box.center()).norm();
    if (d <= config.placeholder_match_distance && d < distance) {
      distance = d;
      best = i;
    }
  }
  return best;
}

// A detection's attributes replace the node's where the detection has them ("unknown" never
// overwrites a known value).
void observe(Node& node, const Detection& detection, std::int64_t seq) {
  node.label = detection.label;
  if (detection.color) node.color = detection.color;
  if (detection.material) node.material = detection.material;
  if (detection.description) node.description = detection.description;
  node.box = detection.box;
  if (!node.first_seen_seq) node.first_seen_seq = seq;
  node.last_seen_seq = seq;
  ++node.observations;
}

}  // namespace

SceneUpdater::SceneUpdater(Store& store, UpdateConfig config)
    : store_(store), config_(std::move(config)) {}

ApplyResult SceneUpdater::apply(const InputLine& line) {
  return std::visit(
      [this](const auto& value) -> ApplyResult {
        using T = std::decay_t<decltype(value)>;
        if constexpr (std::is_same_v<T, Frame>) return apply_frame(value);
        if constexpr (std::is_same_v<T, MapUpdate>) return apply_map(value);
        if constexpr (std::is_same_v<T, ModeChange>) return apply_mode(value);
      },
      line);
}

ApplyResult SceneUpdater::apply_mode(const ModeChange& change) {
  SourceState state = load_source(store_, change.source);
  state.mode = change.mode;
  save_source(store_, change.source, state);
  return {ApplyResult::Outcome::kUnchanged, 0};
}

ApplyResult SceneUpdater::apply_frame(const Frame& frame) {
  SourceState state = load_source(store_, frame.source);
  if (state.last_seq && frame.seq <= *state.last_seq) {
    // A replayed frame is skipped, but its mode field still states the stream's mode, so that
    // replaying a file ends in the mode the first pass ended in.
    if (frame.mode) {
      state.mode = *frame.mode;
      save_source(store_, frame.source, state);
    }
    return {ApplyResult::Outcome::kDuplicate, 0};
  }
  state.mode = frame.mode.value_or(state.mode);
  state.last_seq = frame.seq;

  RevisionInfo info{"frame", frame.source, frame.seq, frame.stamp, state.mode,
                    frame.camera ? std::optional(camera_json(*frame.camera)) : std::nullopt,
                    static_cast<std::int64_t>(frame.detections.size())};
  RevisionWriter writer(store_, info);
  std::vector<Node> live = load_live_nodes(store_);
  std::vector<bool> taken(live.size(), false);
  for (std::size_t i = 0; i < frame.detections.size(); ++i) {
    const Detection& detection = frame.detections[i];
    const Layer layer = layer_of(detection, config_);
    double distance = 0;
    std::optional<std::size_t> match =
        placeholder_match(detection, layer, live, taken, config_, distance);
    if (match) {
      taken[*match] = true;
      Node& node = live[*match];
      std::int64_t observation =
          writer.add_observation(static_cast<int>(i), detection, node.id, "update", {});
      observe(node, detection, frame.seq);
      node.parent_id = parent_for(node, live, config_);
      writer.update(node, {EventKind::kUpdate,
                           "placeholder rule: same label \"" + detection.label + "\", centre " +
                               format_metres(distance) + " from the node's",
                           observation,
                           {{"distance", distance}, {"detection", to_json(detection.box)}}});
    } else {
      std::int64_t observation =
          writer.add_observation(static_cast<int>(i), detection, std::nullopt, "spawn", {});
      Node node;
      node.layer = layer;
      observe(node, detection, frame.seq);
      node.parent_id = parent_for(node, live, config_);
      writer.spawn(node, {EventKind::kSpawn,
                          "placeholder rule: no live " + std::string(to_string(layer)) +
                              " labelled \"" + detection.label + "\" within " +
                              format_metres(config_.placeholder_match_distance),
                          observation,
                          nullptr});
      writer.set_observation_node(observation, node.id);
      live.push_back(node);
      taken.push_back(true);
    }
  }
  save_source(store_, frame.source, state);
  writer.commit();
  return {ApplyResult::Outcome::kApplied, writer.revision()};
}

ApplyResult SceneUpdater::apply_map(const MapUpdate& map) {
  std::vector<Node> live = load_live_nodes(store_);
  auto find_named = [&](Layer layer, const std::string& name) -> Node* {
    for (Node& node : live) {
      if (node.layer == layer && node.name == name) return &node;
    }
    return nullptr;
  };
  // Collect the map's nodes that differ from what is stored; nothing differs: no revision.
  struct Change {
    Node node;
    bool is_new;
  };
  std::vector<Change> changes;
  auto consider = [&](Layer layer, const std::string& name, const std::string& label,
                      const Box& box) {
    Node* existing = find_named(layer, name);
    if (existing && existing->box == box && existing->label == label) return;
    Node node = existing ? *existing : Node{};
    node.layer = layer;
    node.name = name;
    node.label = label;
    node.box = box;
    changes.push_back({node, existing == nullptr});
  };
  for (const Room& room : map.rooms) consider(Layer::kRoom, room.name, room.name, room.box);
  for (const MapSurface& surface : map.surfaces) {
    consider(Layer::kSupport, surface.name, surface.label, surface.box);
  }
  if (changes.empty()) return {ApplyResult::Outcome::kUnchanged, 0};

  RevisionInfo info;
  info.kind = "map";
  RevisionWriter writer(store_, info);
  for (Change& change : changes) {
    std::string what = std::string(change.node.layer == Layer::kRoom ? "room" : "surface") +
                       " \"" + *change.node.name + "\"";
    if (change.is_new) {
      writer.spawn(change.node, {EventKind::kMap, what + " added by the map", std::nullopt,
                                 to_json(change.node.box)});
      live.push_back(change.node);
    } else {
      writer.update(change.node, {EventKind::kMap, what + " replaced by the map", std::nullopt,
                                  to_json(change.node.box)});
      *find_named(change.node.layer, *change.node.name) = change.node;
    }
  }
  // New rooms or surfaces can change where every node belongs.
  for (Node& node : live) {
    std::optional<std::int64_t> parent = parent_for(node, live, config_);
    if (parent == node.parent_id) continue;
    node.parent_id = parent;
    writer.update(node, {EventKind::kReparent, "the map changed where it belongs", std::nullopt,
                         {{"parent", parent ? nlohmann::json(*parent) : nlohmann::json()}}});
  }
  writer.commit();
  return {ApplyResult::Outcome::kApplied, writer.revision()};
}

}  // namespace lost3dsg
