#include "engine/tracking/scene_update.h"

#include "engine/tracking/absence.h"
#include "engine/tracking/apply_decisions.h"
#include "engine/tracking/association.h"
#include "engine/tracking/hierarchy.h"
#include "engine/tracking/reasons.h"
#include "engine/tracking/reidentification.h"
#include "engine/tracking/tracker.h"

namespace lost3dsg {

namespace {

using nlohmann::json;

//! Every source, and those first seen later, switch to `mode`; returns the switches it made.
std::vector<ModeSwitch> switch_every_source(Store& store, Mode mode) {
  std::vector<ModeSwitch> switched;
  for (const auto& [source, from] : store.source_modes()) {
    if (from != mode) switched.push_back({source, from, mode});
  }
  const Mode database_from = store.database_mode();
  if (database_from != mode) switched.push_back({std::nullopt, database_from, mode});
  store.set_every_mode(mode);
  return switched;
}

//! `config`, validated first: an option out of its domain throws before the store is read.
UpdateConfig validated(UpdateConfig config) {
  config.validate();
  return config;
}

//! A room or surface of a map line that differs from what is stored.
struct MapChange {
  Node node;
  bool is_new;
};

}  // namespace

// The updater's parts, each chosen once: the tracker's memory, the association and the absence
// rule the config names, and re-identification.
struct SceneUpdater::State {
  Store& store;
  UpdateConfig config;
  SimilarityModels models;
  Tracker tracker;
  Reidentification reidentification;
  Associator associate;
  AbsenceRule prune;

  State(Store& s, UpdateConfig c, SimilarityModels m)
      : store(s),
        config(validated(std::move(c))),
        models(std::move(m)),
        tracker(store, config, models),
        reidentification(tracker, config),
        associate(association_for(tracker, config)),
        prune(absence_rule_for(tracker, reidentification, config)) {}

  ApplyResult apply_frame(const Frame& frame);
  //! The frame's revision: encode -> associate -> apply the decisions -> prune -> commit, with
  //! the source's `state` saved in it; returns the revision.
  std::int64_t write_frame(const Frame& frame, const SourceState& state, const RevisionInfo& info);
  ApplyResult apply_map(const MapUpdate& map);
  //! The map's rooms and surfaces that differ from what is stored.
  std::vector<MapChange> map_changes(const MapUpdate& map);
  ApplyResult apply_mode(const ModeChange& change);
};

ApplyResult SceneUpdater::State::apply_mode(const ModeChange& change) {
  ApplyResult result;
  store.in_transaction([&] {
    if (change.source) {
      SourceState state = store.source_state(*change.source);
      if (state.mode != change.mode)
        result.switched.push_back({change.source, state.mode, change.mode});
      state.mode = change.mode;
      store.save_source_state(*change.source, state);
    } else {
      result.switched = switch_every_source(store, change.mode);
    }
  });
  return result;
}

ApplyResult SceneUpdater::State::apply_frame(const Frame& frame) {
  SourceState state = store.source_state(frame.source);
  ApplyResult result;
  result.source = frame.source;
  if (frame.mode && *frame.mode != state.mode) {
    result.switched.push_back({frame.source, state.mode, *frame.mode});
    state.mode = *frame.mode;
  }
  result.mode = state.mode;
  if (state.last_seq && frame.seq <= *state.last_seq) {
    // A replayed frame is skipped, but its mode field still states the stream's mode, so that
    // replaying a file ends in the mode the first pass ended in.
    if (!result.switched.empty()) store.save_source_state(frame.source, state);
    result.outcome = ApplyResult::Outcome::kDuplicate;
    return result;
  }
  state.last_seq = frame.seq;

  RevisionInfo info{"frame",
                    frame.source,
                    frame.seq,
                    frame.stamp,
                    state.mode,
                    frame.camera,
                    static_cast<std::int64_t>(frame.detections.size())};
  try {
    result.revision = write_frame(frame, state, info);
  } catch (...) {
    tracker.reload();  // a failed frame leaves the in-memory state as the database has it
    throw;
  }
  result.outcome = ApplyResult::Outcome::kApplied;
  return result;
}

std::int64_t SceneUpdater::State::write_frame(const Frame& frame, const SourceState& state,
                                              const RevisionInfo& info) {
  RevisionWriter writer(store, info);
  const std::vector<Encoded> detections = tracker.encode(frame.detections);
  const std::vector<Decision> decisions = associate(detections, state.mode);
  const std::vector<bool> seen = apply_decisions(
      tracker, reidentification, config, {frame, writer, state.mode}, detections, decisions);
  tracker.expire_pending(writer, frame, writer.revision());
  if (state.mode == Mode::kTracking && frame.camera) prune(writer, frame, seen);
  store.save_source_state(frame.source, state);
  writer.commit();
  return writer.revision();
}

std::vector<MapChange> SceneUpdater::State::map_changes(const MapUpdate& map) {
  std::vector<MapChange> changes;
  auto consider = [&](Layer layer, const std::string& name, const std::string& label,
                      const Box& box) {
    Tracked* existing = tracker.find_named(layer, name);
    if (existing && existing->node.box == box && existing->node.label == label) return;
    Node node = existing ? existing->node : Node{};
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
  return changes;
}

ApplyResult SceneUpdater::State::apply_map(const MapUpdate& map) {
  std::vector<MapChange> changes = map_changes(map);
  if (changes.empty()) return {};  // kUnchanged

  try {
    RevisionInfo info;
    info.kind = "map";
    RevisionWriter writer(store, info);
    for (MapChange& change : changes) {
      const EventRecord event{EventKind::kMap, reasons::map_node(change.node, change.is_new),
                              std::nullopt, box_json(change.node.box)};
      if (change.is_new) {
        writer.spawn(change.node, event);
      } else {
        writer.update(change.node, event);
      }
      tracker.put_map_node(change.node, change.is_new);
    }
    // New rooms or surfaces can change where every node belongs.
    const std::vector<Node> parents = tracker.live_parents();
    for (Tracked& t : tracker.nodes()) {
      if (!Tracker::live(t)) continue;
      std::optional<std::int64_t> parent = parent_for(t.node, parents, config.hierarchy);
      if (parent == t.node.parent_id) continue;
      t.node.parent_id = parent;
      writer.update(t.node, {EventKind::kReparent,
                             reasons::map_reparent(),
                             std::nullopt,
                             {{"parent", parent ? json(*parent) : json()}}});
    }
    writer.commit();
    ApplyResult result;
    result.outcome = ApplyResult::Outcome::kApplied;
    result.revision = writer.revision();
    return result;
  } catch (...) {
    tracker.reload();
    throw;
  }
}

SceneUpdater::SceneUpdater(Store& store, UpdateConfig config, SimilarityModels models)
    : state_(std::make_unique<State>(store, std::move(config), std::move(models))) {}

SceneUpdater::SceneUpdater(Store& store, const UpdateConfig& config)
    : SceneUpdater(store, config, SimilarityModels::from_config(config.models)) {}

SceneUpdater::~SceneUpdater() = default;

const UpdateConfig& SceneUpdater::config() const { return state_->config; }

ApplyResult SceneUpdater::apply(const InputLine& line) {
  return std::visit(
      [this](const auto& value) -> ApplyResult {
        using T = std::decay_t<decltype(value)>;
        if constexpr (std::is_same_v<T, Frame>) return state_->apply_frame(value);
        if constexpr (std::is_same_v<T, MapUpdate>) return state_->apply_map(value);
        if constexpr (std::is_same_v<T, ModeChange>) return state_->apply_mode(value);
      },
      line);
}

}  // namespace lost3dsg
