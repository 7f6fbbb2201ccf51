// engine/store/scene_graph.h: nodes of the scene graph and the writes of one revision.
// Contract: every write goes through a RevisionWriter, which keeps `nodes` (current state),
// `node_versions` (history), `node_boxes` (R*Tree of live boxes), `events` and `observations`
// consistent inside one transaction. Nothing is visible to readers before commit().
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/base/frame.h"
#include "engine/store/store.h"

namespace lost3dsg {

enum class NodeState { kPersistent, kUncertain, kRemoved };
const char* to_string(NodeState state);

//! A node as stored: identity plus its state in one version.
//! Its state is everything but the sighting counters (last_seen_seq, observations): a sighting
//! that changes nothing else is an observation of the node, not a new version of it.
struct Node {
  std::int64_t id = 0;  //!< 0 until spawned
  Layer layer = Layer::kObject;
  std::optional<std::string> name;  //!< rooms and map surfaces
  NodeState state = NodeState::kPersistent;
  std::optional<std::int64_t> parent_id;
  std::string label;
  std::optional<std::string> color, material, description;
  Box box;
  std::optional<std::int64_t> first_seen_seq, last_seen_seq;
  std::int64_t observations = 0;

  bool operator==(const Node&) const = default;
};

//! Whether two nodes are in the same state: equal but for last_seen_seq and observations.
bool same_state(const Node& a, const Node& b);

enum class EventKind { kSpawn, kUpdate, kMove, kUncertain, kRecover, kRemove, kReparent, kMap };
const char* to_string(EventKind kind);

//! Why a node changed, for the audit trail.
struct EventRecord {
  EventKind kind;
  std::string reason;  //!< in words: "in view at rev 41, not detected ..."
  std::optional<std::int64_t> observation_id;
  nlohmann::json details;  //!< null, or the figures that decided it
};

//! Similarity of a detection to the node it was associated with (components may be missing).
struct MatchScore {
  std::optional<double> total, label, colour, material, description;
};

//! What one revision is about: a frame or a map line.
struct RevisionInfo {
  std::string kind;  //!< "frame" or "map"
  std::optional<std::string> source;
  std::optional<std::int64_t> seq;
  std::optional<double> stamp;
  std::optional<Mode> mode;
  //! The frame's camera (stored as JSON, rows::camera_json); nullopt: the frame had none.
  std::optional<Camera> camera;
  std::int64_t n_detections = 0;
};

//! A detection recorded in `observations`, with the revision and frame seq that brought it.
struct StoredObservation {
  std::int64_t id = 0;
  std::int64_t rev = 0;
  std::int64_t seq = 0;
  Detection detection;
};

class RevisionWriter {
 public:
  //! Begins the transaction and allocates the next revision.
  RevisionWriter(Store& store, const RevisionInfo& info);
  RevisionWriter(const RevisionWriter&) = delete;
  RevisionWriter& operator=(const RevisionWriter&) = delete;

  std::int64_t revision() const { return rev_; }

  //! Records one detection of this revision's frame; returns the observation id.
  std::int64_t add_observation(int det_index, const Detection& detection,
                               std::optional<std::int64_t> node_id, const std::string& decision,
                               const MatchScore& score);
  //! Records what became of an observation after the fact: the node it went to (a spawn, a
  //! confirmed pending detection) or none, and its final decision.
  void resolve_observation(std::int64_t observation_id, std::optional<std::int64_t> node_id,
                           const std::string& decision);
  //! Creates `node` (node.id is assigned) with a spawn-like event.
  void spawn(Node& node, const EventRecord& event);
  //! Replaces the node's state; a new version starts at this revision.
  void update(const Node& node, const EventRecord& event);
  //! Stores a sighting that left the node's state as it was (same_state): its last_seen_seq and
  //! observations, no version and no event (its observation row is the record). Counted as an
  //! update in the revision's n_updated.
  void sight(const Node& node);
  //! Removes the node from the live scene; its history stays.
  void remove(std::int64_t node_id, const EventRecord& event);
  //! Stores the node's count of consecutive frames in view and not detected (no new version).
  void set_misses(std::int64_t node_id, int misses);
  //! Stores the live node that may be this node moved, or none (no new version).
  void set_moved_to(std::int64_t node_id, std::optional<std::int64_t> moved_to);
  //! Stores the revisions of the node's first and last detections and its running mean box of
  //! `samples` detections, none when `samples` is 0 (no new version). One statement: it follows
  //! every detection.
  void set_sightings(std::int64_t node_id, std::int64_t first, std::int64_t last, const Box& mean,
                     int samples);
  //! Stores the node's aggregated description embedding (no new version).
  void set_embedding(std::int64_t node_id, const std::string& model, std::int64_t count,
                     std::span<const float> unit_vector);
  //! Adds one vote for each value given (not nullopt) of the node's label, colour and material.
  void vote(std::int64_t node_id, const std::optional<std::string>& label,
            const std::optional<std::string>& color, const std::optional<std::string>& material);
  //! Commits everything; without it, the destructor rolls back.
  void commit();

 private:
  void write_version(const Node& node);
  //! Node boxes in the R*Tree (a filter) as the box grown by a slack, rewritten when it leaves it.
  void write_filter_box(const Node& node);
  void close_version(std::int64_t node_id);
  void record_event(std::int64_t node_id, const EventRecord& event);
  void count(EventKind kind);

  Store& store_;
  Transaction transaction_;
  std::int64_t rev_ = 0;
  std::int64_t counts_[8] = {};
  std::vector<std::int64_t> versioned_;  //!< nodes whose current version began in this revision
};

}  // namespace lost3dsg
