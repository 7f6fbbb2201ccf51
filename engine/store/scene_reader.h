// engine/store/scene_reader.h: reading the scene graph and the scene update's evidence.
// Contract: every read sees committed data only (the store's connection, WAL) and changes
// nothing; lookups by id follow the has/find/get trio: has_node() answers, find_node() returns
// nullopt when there is no such node, get_node() throws std::out_of_range naming the id.
// Thread safety: a SceneReader borrows its Store, and belongs to the Store's thread.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "engine/store/scene_graph.h"
#include "engine/store/store.h"

namespace lost3dsg {

//! One event as the audit trail shows it.
struct EventRow {
  std::int64_t rev = 0;
  std::optional<std::int64_t> seq;  //!< nullopt for a map revision
  std::string kind;
  std::int64_t node_id = 0;
  std::string label;  //!< the node's current label
  std::string reason;
};

//! What the scene update believes of a node between frames, beyond its state (schema 002, 003,
//! 005): current belief, not history.
struct NodeEvidence {
  std::int64_t node_id = 0;
  int misses = 0;                        //!< consecutive frames in view and not detected
  std::optional<std::int64_t> moved_to;  //!< the node it may be, moved (or was merged into)
  std::optional<Box> box_mean;           //!< running mean box at its place; nullopt: none yet
  int box_samples = 0;
  //! Revisions of its first and last detections (seqs are per source; revisions order them all)
  std::optional<std::int64_t> first_seen_rev, last_seen_rev;
  std::string embedding_model;  //!< empty: no description embedding
  std::int64_t embedding_count = 0;
  std::vector<float> embedding;  //!< unit mean of its descriptions' embeddings
  struct Vote {
    std::string attribute;  //!< "label", "color" or "material"
    std::string value;
    std::int64_t votes = 0, last_rev = 0;
  };
  std::vector<Vote> votes;
};

//! A node as it was right after a revision (SceneReader::for_each_node_at). Its text views are
//! valid only during the call that receives it: a scene of 10,000 nodes is read without copying
//! a text (allocations were most of the export's time, bench/query_bench.cpp).
struct NodeAtRevision {
  std::int64_t id = 0;
  Layer layer = Layer::kObject;
  std::optional<std::string_view> name;
  NodeState state = NodeState::kPersistent;
  std::optional<std::int64_t> parent_id;
  std::string_view label;
  std::optional<std::string_view> color, material, description;
  Box box;
  std::optional<std::int64_t> first_seen_seq;
  //! The sighting counters as of the revision, sightings that changed nothing included.
  std::optional<std::int64_t> last_seen_seq;
  std::int64_t observations = 0;
};

//! The node of a NodeAtRevision with its texts copied, for keeping past the visit.
Node owned_node(const NodeAtRevision& at);

//! A detection associated with a node: the frame that brought it and its place in that frame.
struct Sighting {
  std::int64_t node_id = 0;
  std::int64_t seq = 0;
  std::int64_t det_index = 0;
};

//! The frame of a frame revision (frames always carry both).
struct FrameMark {
  std::int64_t seq = 0;
  double stamp = 0;  //!< Unix seconds
};

//! The camera of a frame revision, as the frame gave it.
struct CameraAt {
  std::int64_t rev = 0;
  FrameMark frame;
  Camera camera;
};

class SceneReader {
 public:
  explicit SceneReader(Store& store) : store_(store) {}

  bool has_node(std::int64_t id) const { return find_node(id).has_value(); }
  std::optional<Node> find_node(std::int64_t id) const;
  Node get_node(std::int64_t id) const;
  //! Live (persistent or uncertain) nodes, ordered by id.
  std::vector<Node> live_nodes() const;
  //! Every node that ever existed, removed ones included, ordered by id.
  std::vector<Node> all_nodes() const;
  //! Every node's evidence, ordered by node id (nodes without any have the defaults).
  std::vector<NodeEvidence> node_evidence() const;
  //! Detections waiting for a second sighting (decision "pending", no node), ordered by id;
  //! only those of revision `rev` when given.
  std::vector<StoredObservation> pending_observations(std::optional<std::int64_t> rev = {}) const;
  //! The events of revision `rev`, in the order they were made.
  std::vector<EventRow> events_at(std::int64_t rev) const;
  //! Every node ever stored, removed ones included, counted by layer; a layer without any is
  //! absent.
  std::map<Layer, std::int64_t> nodes_per_layer() const;

  // ---- the scene at a revision (time travel); revision 0 is the empty scene

  //! Calls `visit` once for each node alive (persistent or uncertain) right after `revision`, in
  //! no particular order; all of them as of one committed state. At the head they are read from
  //! the current state, else from the nodes' versions by the faster access path
  //! (Store::versions_access).
  void for_each_node_at(std::int64_t revision,
                        const std::function<void(const NodeAtRevision&)>& visit) const;
  //! The detections associated with a node in revisions 1 .. `revision`, in the order they were
  //! made (by revision, then detection index).
  std::vector<Sighting> sightings_until(std::int64_t revision) const;
  //! The frame of the last frame revision at or before `revision`; nullopt if there is none.
  std::optional<FrameMark> last_frame_at(std::int64_t revision) const;
  //! For each node detected in revisions 1 .. `revision`, the frame of its last detection then
  //! (nodes never detected by then, map nodes, are absent), by node id.
  std::map<std::int64_t, FrameMark> last_sightings_at(std::int64_t revision) const;
  //! The cameras of the frame revisions after `after` up to `revision`, in revision order (the
  //! robot's path); frames without a camera are absent. Throws std::runtime_error for a stored
  //! camera it cannot read.
  std::vector<CameraAt> cameras_between(std::int64_t after, std::int64_t revision) const;

 private:
  //! The nodes satisfying `condition` (fixed SQL text, never input), ordered by id.
  std::vector<Node> nodes_where(std::string_view condition) const;

  Store& store_;
};

}  // namespace lost3dsg
