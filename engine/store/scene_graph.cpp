#include "engine/store/scene_graph.h"

#include <algorithm>
#include <stdexcept>

#include "engine/store/embedding_cache.h"
#include "engine/store/rows.h"

namespace lost3dsg {

using rows::bind_box;
using rows::bind_state;

namespace {

constexpr std::int64_t kOpenEnd = 9223372036854775807;  // rev_to of a current version

}  // namespace

const char* to_string(NodeState state) {
  switch (state) {
    case NodeState::kPersistent:
      return "persistent";
    case NodeState::kUncertain:
      return "uncertain";
    case NodeState::kRemoved:
      return "removed";
  }
  return "persistent";
}

const char* to_string(EventKind kind) {
  static const char* names[] = {"spawn",   "update", "move",     "uncertain",
                                "recover", "remove", "reparent", "map"};
  return names[static_cast<int>(kind)];
}

bool same_state(const Node& a, const Node& b) {
  Node b_counted_as_a = b;
  b_counted_as_a.last_seen_seq = a.last_seen_seq;
  b_counted_as_a.observations = a.observations;
  return a == b_counted_as_a;
}

RevisionWriter::RevisionWriter(Store& store, const RevisionInfo& info)
    : store_(store), transaction_(store.db()) {
  auto stmt = store_.db().prepare_cached(
      "INSERT INTO revisions (kind, source, seq, stamp, mode, camera, applied_at, n_detections) "
      "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8)");
  stmt.bind(1, info.kind).bind(2, info.source).bind(3, info.seq).bind(4, info.stamp);
  stmt.bind(5, info.mode ? std::optional<std::string>(to_string(*info.mode)) : std::nullopt);
  stmt.bind(6, info.camera ? std::optional<std::string>(rows::camera_json(*info.camera).dump())
                           : std::nullopt);
  stmt.bind(7, rows::wall_clock()).bind(8, info.n_detections);
  stmt.run();
  rev_ = store_.db().last_insert_rowid();
}

std::int64_t RevisionWriter::add_observation(int det_index, const Detection& detection,
                                             std::optional<std::int64_t> node_id,
                                             const std::string& decision, const MatchScore& score) {
  auto stmt = store_.db().prepare_cached(
      "INSERT INTO observations (rev, det_index, node_id, decision, label, color, material, "
      "description, min_x, min_y, min_z, max_x, max_y, max_z, confidence, layer, truth, score, "
      "s_label, s_colour, s_material, s_description) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, "
      "?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17, ?18, ?19, ?20, ?21, ?22)");
  stmt.bind(1, rev_).bind(2, det_index).bind(3, node_id).bind(4, decision);
  stmt.bind(5, detection.label).bind(6, detection.color).bind(7, detection.material);
  stmt.bind(8, detection.description);
  bind_box(stmt, 9, detection.box);
  stmt.bind(15, detection.confidence);
  stmt.bind(
      16, detection.layer ? std::optional<std::string>(to_string(*detection.layer)) : std::nullopt);
  stmt.bind(17, detection.truth);
  stmt.bind(18, score.total).bind(19, score.label).bind(20, score.colour);
  stmt.bind(21, score.material).bind(22, score.description);
  stmt.run();
  return store_.db().last_insert_rowid();
}

void RevisionWriter::resolve_observation(std::int64_t observation_id,
                                         std::optional<std::int64_t> node_id,
                                         const std::string& decision) {
  auto stmt = store_.db().prepare_cached(
      "UPDATE observations SET node_id = ?1, decision = ?2 WHERE id = ?3");
  stmt.bind(1, node_id).bind(2, decision).bind(3, observation_id).run();
}

void RevisionWriter::spawn(Node& node, const EventRecord& event) {
  auto stmt = store_.db().prepare_cached(
      "INSERT INTO nodes (layer, name, state, parent_id, label, color, material, description, "
      "min_x, min_y, min_z, max_x, max_y, max_z, first_seen_seq, last_seen_seq, observations, "
      "created_rev, updated_rev) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, "
      "?14, ?15, ?16, ?17, ?18, ?18)");
  bind_state(stmt, 1, node);
  stmt.bind(18, rev_);
  stmt.run();
  node.id = store_.db().last_insert_rowid();
  write_version(node);
  record_event(node.id, event);
}

void RevisionWriter::update(const Node& node, const EventRecord& event) {
  if (node.state == NodeState::kRemoved) throw std::logic_error("update() of a removed node");
  auto stmt = store_.db().prepare_cached(
      "UPDATE nodes SET layer = ?1, name = ?2, state = ?3, parent_id = ?4, label = ?5, color = ?6, "
      "material = ?7, description = ?8, min_x = ?9, min_y = ?10, min_z = ?11, max_x = ?12, "
      "max_y = ?13, max_z = ?14, first_seen_seq = ?15, last_seen_seq = ?16, observations = ?17, "
      "updated_rev = ?18 WHERE id = ?19");
  bind_state(stmt, 1, node);
  stmt.bind(18, rev_).bind(19, node.id);
  stmt.run();
  close_version(node.id);
  write_version(node);
  record_event(node.id, event);
}

void RevisionWriter::sight(const Node& node) {
  auto stmt = store_.db().prepare_cached(
      "UPDATE nodes SET last_seen_seq = ?1, observations = ?2 WHERE id = ?3");
  stmt.bind(1, node.last_seen_seq).bind(2, node.observations).bind(3, node.id).run();
  // A version begun in this revision holds the counters as of the revision's end.
  if (std::find(versioned_.begin(), versioned_.end(), node.id) != versioned_.end()) {
    auto version = store_.db().prepare_cached(
        "UPDATE node_versions SET last_seen_seq = ?1, observations = ?2 "
        "WHERE node_id = ?3 AND rev_from = ?4");
    version.bind(1, node.last_seen_seq).bind(2, node.observations).bind(3, node.id).bind(4, rev_);
    version.run();
  }
  count(EventKind::kUpdate);
}

void RevisionWriter::remove(std::int64_t node_id, const EventRecord& event) {
  auto stmt = store_.db().prepare_cached(
      "UPDATE nodes SET state = 'removed', updated_rev = ?1 WHERE id = ?2");
  stmt.bind(1, rev_).bind(2, node_id).run();
  close_version(node_id);
  auto box = store_.db().prepare_cached("DELETE FROM node_boxes WHERE node_id = ?1");
  box.bind(1, node_id).run();
  record_event(node_id, event);
}

void RevisionWriter::set_misses(std::int64_t node_id, int misses) {
  auto stmt = store_.db().prepare_cached("UPDATE nodes SET misses = ?1 WHERE id = ?2");
  stmt.bind(1, misses).bind(2, node_id).run();
}

void RevisionWriter::set_moved_to(std::int64_t node_id, std::optional<std::int64_t> moved_to) {
  auto stmt = store_.db().prepare_cached("UPDATE nodes SET moved_to = ?1 WHERE id = ?2");
  stmt.bind(1, moved_to).bind(2, node_id).run();
}

void RevisionWriter::set_sightings(std::int64_t node_id, std::int64_t first, std::int64_t last,
                                   const Box& mean, int samples) {
  if (samples <= 0) {  // no mean: none is read back either
    auto stmt = store_.db().prepare_cached(
        "UPDATE nodes SET first_seen_rev = ?1, last_seen_rev = ?2, mean_min_x = NULL, mean_min_y "
        "= NULL, mean_min_z = NULL, mean_max_x = NULL, mean_max_y = NULL, mean_max_z = NULL, "
        "mean_samples = 0 WHERE id = ?3");
    stmt.bind(1, first).bind(2, last).bind(3, node_id).run();
    return;
  }
  auto stmt = store_.db().prepare_cached(
      "UPDATE nodes SET first_seen_rev = ?1, last_seen_rev = ?2, mean_min_x = ?3, mean_min_y = ?4, "
      "mean_min_z = ?5, mean_max_x = ?6, mean_max_y = ?7, mean_max_z = ?8, mean_samples = ?9 "
      "WHERE id = ?10");
  stmt.bind(1, first).bind(2, last);
  bind_box(stmt, 3, mean);
  stmt.bind(9, samples).bind(10, node_id).run();
}

void RevisionWriter::set_embedding(std::int64_t node_id, const std::string& model,
                                   std::int64_t count, std::span<const float> unit_vector) {
  auto stmt = store_.db().prepare_cached(
      "INSERT INTO node_embeddings (node_id, model, count, vector) VALUES (?1, ?2, ?3, ?4) "
      "ON CONFLICT (node_id) DO UPDATE SET model = excluded.model, count = excluded.count, "
      "vector = excluded.vector");
  stmt.bind(1, node_id).bind(2, model).bind(3, count).bind_blob(4, to_blob(unit_vector)).run();
}

void RevisionWriter::vote(std::int64_t node_id, const std::optional<std::string>& label,
                          const std::optional<std::string>& color,
                          const std::optional<std::string>& material) {
  // One statement for the three: per detection, statements cost more than the rows they write.
  auto stmt = store_.db().prepare_cached(
      "INSERT INTO node_attribute_votes (node_id, attribute, value, votes, last_rev) "
      "SELECT ?1, column1, column2, 1, ?5 FROM "
      "(VALUES ('label', ?2), ('color', ?3), ('material', ?4)) WHERE column2 IS NOT NULL "
      "ON CONFLICT (node_id, attribute, value) "
      "DO UPDATE SET votes = votes + 1, last_rev = excluded.last_rev");
  stmt.bind(1, node_id).bind(2, label).bind(3, color).bind(4, material).bind(5, rev_).run();
}

void RevisionWriter::write_version(const Node& node) {
  auto stmt = store_.db().prepare_cached(
      "INSERT INTO node_versions (node_id, rev_from, state, parent_id, label, color, material, "
      "description, min_x, min_y, min_z, max_x, max_y, max_z, first_seen_seq, last_seen_seq, "
      "observations) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, "
      "?16, ?17)");
  stmt.bind(1, node.id).bind(2, rev_).bind(3, to_string(node.state)).bind(4, node.parent_id);
  stmt.bind(5, node.label).bind(6, node.color).bind(7, node.material).bind(8, node.description);
  bind_box(stmt, 9, node.box);
  stmt.bind(15, node.first_seen_seq).bind(16, node.last_seen_seq).bind(17, node.observations);
  stmt.run();
  versioned_.push_back(node.id);
  write_filter_box(node);
}

void RevisionWriter::write_filter_box(const Node& node) {
  // The R*Tree is a candidate filter: queries test the exact box of `nodes` after it. It holds
  // the box grown by kFilterSlack and is rewritten only when the box leaves that, so a node seen
  // again at its place (its box jitters by millimetres) rewrites no R*Tree pages.
  constexpr double kFilterSlack = 0.02;  // metres
  {
    auto stored = store_.db().prepare_cached(
        "SELECT min_x, max_x, min_y, max_y, min_z, max_z FROM node_boxes WHERE node_id = ?1");
    stored.bind(1, node.id);
    if (stored.step()) {
      bool inside = true;
      for (int axis = 0; axis < 3; ++axis) {
        inside = inside && stored.column_double(2 * axis) <= node.box.min[axis] &&
                 stored.column_double(2 * axis + 1) >= node.box.max[axis];
      }
      if (inside) return;
    }
  }
  auto box = store_.db().prepare_cached(
      "INSERT OR REPLACE INTO node_boxes (node_id, min_x, max_x, min_y, max_y, min_z, max_z) "
      "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)");
  box.bind(1, node.id);
  for (int axis = 0; axis < 3; ++axis) {
    box.bind(2 + 2 * axis, node.box.min[axis] - kFilterSlack)
        .bind(3 + 2 * axis, node.box.max[axis] + kFilterSlack);
  }
  box.run();
}

void RevisionWriter::close_version(std::int64_t node_id) {
  // A version begun in this very revision is superseded, not closed: [rev, rev) would be empty.
  auto superseded =
      store_.db().prepare_cached("DELETE FROM node_versions WHERE node_id = ?1 AND rev_from = ?2");
  superseded.bind(1, node_id).bind(2, rev_).run();
  // The open version is the node's latest: found by the primary key, not by the index on rev_to,
  // which SQLite would otherwise search through every live node's open version.
  auto close = store_.db().prepare_cached(
      "UPDATE node_versions SET rev_to = ?1 WHERE node_id = ?2 AND rev_to = ?3 AND rev_from = "
      "(SELECT rev_from FROM node_versions WHERE node_id = ?2 ORDER BY rev_from DESC LIMIT 1)");
  close.bind(1, rev_).bind(2, node_id).bind(3, kOpenEnd).run();
}

void RevisionWriter::record_event(std::int64_t node_id, const EventRecord& event) {
  auto stmt = store_.db().prepare_cached(
      "INSERT INTO events (rev, node_id, kind, reason, observation_id, details) "
      "VALUES (?1, ?2, ?3, ?4, ?5, ?6)");
  stmt.bind(1, rev_).bind(2, node_id).bind(3, to_string(event.kind)).bind(4, event.reason);
  stmt.bind(5, event.observation_id);
  stmt.bind(
      6, event.details.is_null() ? std::nullopt : std::optional<std::string>(event.details.dump()));
  stmt.run();
  count(event.kind);
}

void RevisionWriter::count(EventKind kind) { ++counts_[static_cast<int>(kind)]; }

void RevisionWriter::commit() {
  auto stmt = store_.db().prepare_cached(
      "UPDATE revisions SET n_spawned = ?1, n_updated = ?2, n_moved = ?3, n_uncertain = ?4, "
      "n_recovered = ?5, n_removed = ?6 WHERE rev = ?7");
  auto n = [&](EventKind kind) { return counts_[static_cast<int>(kind)]; };
  stmt.bind(1, n(EventKind::kSpawn)).bind(2, n(EventKind::kUpdate)).bind(3, n(EventKind::kMove));
  stmt.bind(4, n(EventKind::kUncertain)).bind(5, n(EventKind::kRecover));
  stmt.bind(6, n(EventKind::kRemove)).bind(7, rev_);
  stmt.run();
  transaction_.commit();
}

}  // namespace lost3dsg
