// engine/store/scene_reader.h: reading the scene graph and the scene update's evidence.
// Contract: every read sees committed data only (the store's connection, WAL) and changes
// nothing; lookups by id follow the has/find/get trio: has_node() answers, find_node() returns
// nullopt when there is no such node, get_node() throws std::out_of_range naming the id.
// Thread safety: a SceneReader borrows its Store, and belongs to the Store's thread.
#pragma once

#include <cstdint>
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

 private:
  //! The nodes satisfying `condition` (fixed SQL text, never input), ordered by id.
  std::vector<Node> nodes_where(std::string_view condition) const;

  Store& store_;
};

}  // namespace lost3dsg
