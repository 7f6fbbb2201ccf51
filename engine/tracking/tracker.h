// engine/tracking/tracker.h: the scene update's memory between frames — every node it tracks
// (live ones, and removed ones that may come back), the detections waiting for confirmation and
// the index that finds candidates among the nodes — and the changes of a node that every step of
// a frame makes alike. Private to engine/tracking.
// Contract: a node's index into nodes() names it for the tracker's life (nodes are appended, never
// erased); every change of a node's box, label or description is filed in the index (file()).
// The tracker writes only through the RevisionWriter it is given.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/store/embedding_cache.h"
#include "engine/store/scene_graph.h"
#include "engine/store/store.h"
#include "engine/tracking/node_index.h"
#include "engine/tracking/similarity_models.h"
#include "engine/tracking/tracked.h"
#include "engine/tracking/update_config.h"
#include "engine/tracking/visibility.h"

namespace lost3dsg {

inline double box_diagonal(const Box& box) { return box.size().norm(); }

class Tracker {
 public:
  //! Reads every node and pending detection of `store`. `store`, `config` and `models` are
  //! borrowed: they must outlive the tracker.
  Tracker(Store& store, const UpdateConfig& config, const SimilarityModels& models);

  std::vector<Tracked>& nodes() { return nodes_; }
  const std::vector<Tracked>& nodes() const { return nodes_; }
  static bool live(const Tracked& t) { return t.node.state != NodeState::kRemoved; }
  const LsfOptions& options() const { return options_; }
  //! The sentence model's encoder through the embedding cache; null without a sentence model.
  CachedEncoder* encoder() const { return encoder_.get(); }

  //! After a failed revision: the database rolled back, so the state is read again from it.
  void reload();
  //! The detections with their attributes encoded for the LSF (descriptions in one batch).
  std::vector<Encoded> encode(std::vector<Detection> detections);

  //! "At the node's place": centres within this distance, for boxes of these diagonals.
  double near_gate(double diagonal, double other_diagonal) const {
    return config_.match.near_gate +
           config_.match.near_gate_per_size * std::max(diagonal, other_diagonal);
  }
  //! Indices of the nodes of `e`'s layer that may be candidates: near its box, or labelled alike.
  std::vector<std::size_t> near_candidates(const Encoded& e) const;
  //! Indices of the nodes of `layer` that may be a far match of `attributes` (a move, a link to
  //! one, a re-identification): described alike, or, without descriptions, labelled alike.
  std::vector<std::size_t> far_candidates(Layer layer, const LsfAttributes& attributes);
  //! Indices of the surfaces and objects whose box may be within the camera's range, sorted.
  std::vector<std::size_t> in_camera_range(const Camera& camera) const;
  //! The box's visibility in a frame with a camera, by the config's view options.
  Visibility visibility_in(const Box& box, const Frame& frame) const;
  //! The box of an object as it rests on its parent surface: moved up or down so that its
  //! bottom is the surface's top (the hierarchy put it there within
  //! support_height_tolerance); other nodes' boxes as they are. A detector's box floats
  //! centimetres off; depth meeting a thin object under a floating box must not read as empty.
  Box resting_box(const Tracked& tracked) const;

  //! Whether an unmatched detection waits for a second sighting before it becomes a node.
  bool needs_confirmation(const Detection& detection) const;
  //! Takes the pending detection that `e` confirms, if any (its description view unbound).
  std::optional<Pending> take_confirmed(const Encoded& e);
  void wait_for_confirmation(Pending pending);
  //! Resolves as "unconfirmed" the pending detections that lapse in the frame of revision `rev`.
  void expire_pending(RevisionWriter& writer, const Frame& frame, std::int64_t rev);

  //! Files nodes()[n] in the index under its current box, label and description.
  void file(std::size_t n);
  //! Appends a node and files it.
  void add(Tracked tracked);
  //! A room or surface of the map: a new node, or the live node of its layer and name replaced.
  void put_map_node(const Node& node, bool is_new);
  //! The live node of the map with this layer and name; null if none.
  Tracked* find_named(Layer layer, const std::string& name);

  //! A detection of the node at `seq` and revision `rev`: its box, seen revisions, votes, mean
  //! description and description text. `decision`: how the detection was matched to the node
  //! (none: it spawned the node).
  void observe(Tracked& tracked, const Encoded& detection, std::int64_t seq, std::int64_t rev,
               const Decision* decision);
  //! Stores what a detection (matched by `decision`; none: a spawn) added to the node's
  //! aggregates: votes, mean embedding, mean box.
  void write_aggregates(RevisionWriter& writer, Tracked& tracked, const Encoded& detection,
                        const Decision* decision);

  //! The nodes a parent can be (parent_for looks at rooms and surfaces only).
  std::vector<Node> live_parents() const;
  void reparent(Tracked& tracked);
  void link_move(RevisionWriter& writer, Tracked& tracked, std::optional<std::int64_t> moved_to);
  //! Seen, merged or removed: no misses, written only when there were some (most sightings).
  void clear_misses(RevisionWriter& writer, Tracked& tracked);
  //! Removes nodes()[index] for `reason`; whatever rested on it is reparented.
  void remove(RevisionWriter& writer, std::size_t index, const std::string& reason,
              const nlohmann::json& details);

 private:
  void load();
  //! Appends to nodes_, noting rooms and surfaces in parents_.
  void append(Tracked tracked);
  Layer layer_of(const Detection& detection) const;
  //! Adds a detection's box to the node's mean box (started again at a new place: a move, or a
  //! centre beyond half a box diagonal from the mean's) and moves the node's box to the mean when
  //! it drifted by more than box_tolerance.
  void follow_box(Tracked& tracked, const Box& seen, bool new_place) const;
  //! The node's description text, given a detection with another: ours keeps the text whose
  //! embedding is nearer the node's mean embedding (a paraphrase is not a change of the node);
  //! the paper, or without embeddings, the latest text.
  void choose_description(Tracked& tracked, const Encoded& detection);

  Store& store_;
  const UpdateConfig& config_;
  LsfOptions options_;
  std::unique_ptr<CachedEncoder> encoder_;  // null without a sentence model
  AttributeMemo attribute_memo_;            // labels, colours and materials, encoded
  std::vector<Tracked> nodes_;              // live nodes, and removed ones that may come back
  std::vector<std::size_t> parents_;        // indices in nodes_ of rooms and surfaces, in order
  std::vector<Pending> pending_;            // detections waiting for confirmation
  NodeIndex index_[3];                      // `nodes_` by place and label, per Layer
};

}  // namespace lost3dsg
