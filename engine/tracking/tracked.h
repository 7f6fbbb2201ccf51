// engine/tracking/tracked.h: what the scene update holds between and within frames — a tracked
// node with its aggregates, a detection encoded for the LSF, a detection waiting for its
// confirmation, and what the association decided for a detection. Private to engine/tracking.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "engine/base/frame.h"
#include "engine/similarity/lsf.h"
#include "engine/store/scene_graph.h"

namespace lost3dsg {

struct Vote {
  std::int64_t votes = 0;
  std::int64_t last_rev = 0;
};

//! The attributes a node's detections vote for, in the order of Tracked::votes.
inline constexpr const char* kVotedAttributes[] = {"label", "color", "material"};

//! What the updater knows about a node between frames.
struct Tracked {
  Node node;
  int misses = 0;  // consecutive frames in view and not detected
  // Live: a node seen far away that may be this one, moved. Removed: the node it was merged into.
  std::optional<std::int64_t> moved_to;
  std::vector<float> description;  // unit mean of the descriptions' embeddings; empty: none
  std::int64_t description_count = 0;
  Box box_mean;         // running mean of the detections' boxes at its place
  int box_samples = 0;  // detections in box_mean (at most box_window); 0: none yet
  // Revisions of the first and last detections: the one order of all sources' frames (seqs are
  // per source). 0: never detected.
  std::int64_t first_seen_rev = 0, last_seen_rev = 0;
  std::map<std::string, Vote> votes[3];  // per kVotedAttributes: value -> votes
  LsfAttributes attributes;              // encoded label, colour, material (+ description view)

  const LsfAttributes& lsf_view() {
    attributes.description = description;
    return attributes;
  }
  void encode(AttributeMemo& memo) {
    attributes.label = memo.term(node.label);
    attributes.colour = memo.colour(node.color.value_or(""));
    attributes.material = memo.term(node.material.value_or(""));
  }
};

//! A detection with its attributes encoded once. attributes.description views `description`:
//! after a copy, bind() points it at the copy's own vector.
struct Encoded {
  Detection detection;
  Layer layer;
  std::vector<float> description;
  LsfAttributes attributes;

  const LsfAttributes& bind() {
    attributes.description = description;
    return attributes;
  }
};

//! A low-confidence detection that matched nothing: it becomes a node only when a second
//! detection confirms it (a false detection is rarely repeated at the same place).
struct Pending {
  Encoded encoded;
  std::int64_t observation;  // its row in `observations`, decision "pending"
  std::int64_t rev;
  std::int64_t seq;
};

//! What the association decided for one detection.
struct Decision {
  enum class Kind { kSpawn, kUpdate, kMove, kRecover, kReplace, kDrop } kind = Kind::kSpawn;
  std::size_t node = 0;      // index into Tracker::nodes() (update, move, recover, replace)
  LsfComponents components;  // against that node (or the best node, for a spawn)
  double distance = 0;       // between centres
  std::optional<std::int64_t> best_other;  // spawn: the best node that did not match
  bool ambiguous_move = false;      // spawn beside a look-alike far away: mark `node` uncertain
  bool far = false;                 // matched beyond the node's near gate (a move)
  bool place_only = false;          // matched at the node's place on the place alone
  std::optional<std::size_t> link;  // spawn: the far node it may be, moved (its moved_to)
};

}  // namespace lost3dsg
