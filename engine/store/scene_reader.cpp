#include "engine/store/scene_reader.h"

#include <map>
#include <stdexcept>

#include "engine/store/embedding_cache.h"
#include "engine/store/rows.h"

namespace lost3dsg {

namespace {

//! The select of NodeAtRevision's columns: from `nodes` (aliased `n`, the current state), or from
//! `node_versions` (aliased `v`) as of the revision bound as ?1. A version holds the sighting
//! counters as of its start; the sightings after it that changed nothing are `observations`
//! rows of the node (docs/schema.md), added here.
std::string columns_at_revision(bool from_versions) {
  const std::string state = from_versions ? "v." : "n.";
  const std::string sql = "SELECT n.id, n.layer, n.name, " + rows::node_state_columns(state) +
                          ", " + state + "first_seen_seq";
  if (!from_versions) return sql + ", n.last_seen_seq, n.observations ";
  const std::string later_sightings =
      "o.node_id = v.node_id AND o.rev > v.rev_from AND o.rev <= ?1";
  return sql +
         ", coalesce((SELECT r.seq FROM observations o JOIN revisions r ON r.rev = o.rev WHERE " +
         later_sightings + " ORDER BY o.rev DESC LIMIT 1), v.last_seen_seq), " +
         "v.observations + (SELECT count(*) FROM observations o WHERE " + later_sightings + ") ";
}

//! The node in a row of columns_at_revision(); its views are into the row.
NodeAtRevision read_node_at(const Statement& row) {
  NodeAtRevision node;
  node.id = row.column_int(0);
  node.layer = rows::parse_layer(row.column_text_view(1).value_or(""));
  node.name = row.column_text_view(2);
  node.state = rows::parse_state(row.column_text_view(3).value_or(""));
  node.parent_id = row.column_optional_int(4);
  node.label = row.column_text_view(5).value_or("");
  node.color = row.column_text_view(6);
  node.material = row.column_text_view(7);
  node.description = row.column_text_view(8);
  node.box = rows::read_box(row, 9);
  node.first_seen_seq = row.column_optional_int(15);
  node.last_seen_seq = row.column_optional_int(16);
  node.observations = row.column_int(17);
  return node;
}

std::optional<std::string> owned(std::optional<std::string_view> text) {
  return text ? std::optional<std::string>(*text) : std::nullopt;
}

}  // namespace

Node owned_node(const NodeAtRevision& at) {
  Node node;
  node.id = at.id;
  node.layer = at.layer;
  node.name = owned(at.name);
  node.state = at.state;
  node.parent_id = at.parent_id;
  node.label = std::string(at.label);
  node.color = owned(at.color);
  node.material = owned(at.material);
  node.description = owned(at.description);
  node.box = at.box;
  node.first_seen_seq = at.first_seen_seq;
  node.last_seen_seq = at.last_seen_seq;
  node.observations = at.observations;
  return node;
}

std::optional<Node> SceneReader::find_node(std::int64_t id) const {
  auto stmt =
      store_.db().prepare_cached("SELECT " + rows::node_columns() + " FROM nodes WHERE id = ?1");
  stmt.bind(1, id);
  if (!stmt.step()) return std::nullopt;
  return rows::read_node(stmt);
}

Node SceneReader::get_node(std::int64_t id) const {
  std::optional<Node> node = find_node(id);
  if (!node) throw std::out_of_range("no node #" + std::to_string(id));
  return *node;
}

std::vector<Node> SceneReader::nodes_where(std::string_view condition) const {
  auto stmt = store_.db().prepare("SELECT " + rows::node_columns() + " FROM nodes WHERE " +
                                  std::string(condition) + " ORDER BY id");
  std::vector<Node> nodes;
  while (stmt.step()) nodes.push_back(rows::read_node(stmt));
  return nodes;
}

std::vector<Node> SceneReader::live_nodes() const { return nodes_where("state != 'removed'"); }

std::vector<Node> SceneReader::all_nodes() const { return nodes_where("1"); }

std::vector<NodeEvidence> SceneReader::node_evidence() const {
  std::vector<NodeEvidence> evidence;
  std::map<std::int64_t, std::size_t> position;  // node id -> index into evidence
  auto nodes = store_.db().prepare(
      "SELECT id, misses, moved_to, mean_min_x, mean_min_y, mean_min_z, mean_max_x, mean_max_y, "
      "mean_max_z, mean_samples, first_seen_rev, last_seen_rev FROM nodes ORDER BY id");
  while (nodes.step()) {
    NodeEvidence e;
    e.node_id = nodes.column_int(0);
    e.misses = static_cast<int>(nodes.column_int(1));
    e.moved_to = nodes.column_optional_int(2);
    if (nodes.column_optional_double(3)) {
      e.box_mean = rows::read_box(nodes, 3);
      e.box_samples = static_cast<int>(nodes.column_int(9));
    }
    e.first_seen_rev = nodes.column_optional_int(10);
    e.last_seen_rev = nodes.column_optional_int(11);
    position[e.node_id] = evidence.size();
    evidence.push_back(std::move(e));
  }
  auto embeddings =
      store_.db().prepare("SELECT node_id, model, count, vector FROM node_embeddings");
  while (embeddings.step()) {
    auto it = position.find(embeddings.column_int(0));
    if (it == position.end()) continue;
    NodeEvidence& e = evidence[it->second];
    e.embedding_model = embeddings.column_text(1);
    e.embedding_count = embeddings.column_int(2);
    e.embedding = from_blob(embeddings.column_blob(3));
  }
  auto votes = store_.db().prepare(
      "SELECT node_id, attribute, value, votes, last_rev FROM node_attribute_votes");
  while (votes.step()) {
    auto it = position.find(votes.column_int(0));
    if (it == position.end()) continue;
    evidence[it->second].votes.push_back(
        {votes.column_text(1), votes.column_text(2), votes.column_int(3), votes.column_int(4)});
  }
  return evidence;
}

std::vector<StoredObservation> SceneReader::pending_observations(
    std::optional<std::int64_t> rev) const {
  auto stmt = store_.db().prepare(
      "SELECT o.id, o.rev, r.seq, o.label, o.color, o.material, o.description, o.min_x, o.min_y, "
      "o.min_z, o.max_x, o.max_y, o.max_z, o.confidence, o.layer, o.truth FROM observations o "
      "JOIN revisions r ON r.rev = o.rev "
      "WHERE o.decision = 'pending' AND o.node_id IS NULL AND (?1 IS NULL OR o.rev = ?1) "
      "ORDER BY o.id");
  stmt.bind(1, rev);
  std::vector<StoredObservation> pending;
  while (stmt.step()) {
    StoredObservation o{stmt.column_int(0), stmt.column_int(1), stmt.column_int(2), {}};
    Detection& d = o.detection;
    d.label = stmt.column_text(3);
    d.color = stmt.column_optional_text(4);
    d.material = stmt.column_optional_text(5);
    d.description = stmt.column_optional_text(6);
    d.box = rows::read_box(stmt, 7);
    d.confidence = stmt.column_optional_double(13);
    if (auto layer = stmt.column_optional_text(14)) d.layer = rows::parse_layer(*layer);
    d.truth = stmt.column_optional_text(15);
    pending.push_back(std::move(o));
  }
  return pending;
}

std::vector<EventRow> SceneReader::events_at(std::int64_t rev) const {
  auto stmt = store_.db().prepare(
      "SELECT r.rev, r.seq, e.kind, e.node_id, n.label, e.reason FROM events e "
      "JOIN revisions r ON r.rev = e.rev JOIN nodes n ON n.id = e.node_id "
      "WHERE e.rev = ?1 ORDER BY e.id");
  stmt.bind(1, rev);
  std::vector<EventRow> events;
  while (stmt.step()) {
    events.push_back({stmt.column_int(0), stmt.column_optional_int(1), stmt.column_text(2),
                      stmt.column_int(3), stmt.column_text(4), stmt.column_text(5)});
  }
  return events;
}

std::map<Layer, std::int64_t> SceneReader::nodes_per_layer() const {
  auto stmt = store_.db().prepare("SELECT layer, count(*) FROM nodes GROUP BY layer");
  std::map<Layer, std::int64_t> counts;
  while (stmt.step()) counts[rows::parse_layer(stmt.column_text(0))] = stmt.column_int(1);
  return counts;
}

void SceneReader::for_each_node_at(std::int64_t revision,
                                   const std::function<void(const NodeAtRevision&)>& visit) const {
  ReadTransaction snapshot(store_.db());  // whether it is the head, and the nodes, from one commit
  const bool head = revision == store_.head_revision();
  const std::string sql =
      head ? columns_at_revision(false) + "FROM nodes n WHERE n.state != 'removed'"
           : columns_at_revision(true) +
                 Store::versions_alive_at(store_.versions_access(revision), "?1");
  auto stmt = store_.db().prepare(sql);
  if (!head) stmt.bind(1, revision);
  while (stmt.step()) visit(read_node_at(stmt));
}

std::vector<Sighting> SceneReader::sightings_until(std::int64_t revision) const {
  auto stmt = store_.db().prepare(
      "SELECT o.node_id, r.seq, o.det_index FROM observations o JOIN revisions r ON r.rev = o.rev "
      "WHERE o.rev <= ?1 AND o.node_id IS NOT NULL ORDER BY o.rev, o.det_index");
  stmt.bind(1, revision);
  std::vector<Sighting> sightings;
  while (stmt.step())
    sightings.push_back({stmt.column_int(0), stmt.column_int(1), stmt.column_int(2)});
  return sightings;
}

std::optional<FrameMark> SceneReader::last_frame_at(std::int64_t revision) const {
  auto stmt = store_.db().prepare(
      "SELECT seq, stamp FROM revisions WHERE kind = 'frame' AND rev <= ?1 ORDER BY rev DESC "
      "LIMIT 1");
  stmt.bind(1, revision);
  if (!stmt.step()) return std::nullopt;
  return FrameMark{stmt.column_int(0), stmt.column_double(1)};
}

std::map<std::int64_t, FrameMark> SceneReader::last_sightings_at(std::int64_t revision) const {
  auto stmt = store_.db().prepare(
      "SELECT s.node_id, r.seq, r.stamp FROM (SELECT node_id, max(rev) AS rev FROM observations "
      "WHERE rev <= ?1 AND node_id IS NOT NULL GROUP BY node_id) s JOIN revisions r ON r.rev = "
      "s.rev");
  stmt.bind(1, revision);
  std::map<std::int64_t, FrameMark> sightings;
  while (stmt.step())
    sightings[stmt.column_int(0)] = FrameMark{stmt.column_int(1), stmt.column_double(2)};
  return sightings;
}

std::vector<CameraAt> SceneReader::cameras_between(std::int64_t after,
                                                   std::int64_t revision) const {
  auto stmt = store_.db().prepare(
      "SELECT rev, seq, stamp, camera FROM revisions WHERE kind = 'frame' AND camera IS NOT NULL "
      "AND rev > ?1 AND rev <= ?2 ORDER BY rev");
  stmt.bind(1, after).bind(2, revision);
  std::vector<CameraAt> cameras;
  while (stmt.step()) {
    cameras.push_back({stmt.column_int(0), FrameMark{stmt.column_int(1), stmt.column_double(2)},
                       rows::read_camera_json(stmt.column_text_view(3).value_or(""))});
  }
  return cameras;
}

}  // namespace lost3dsg
