// engine/tracking/reasons.h: the words and figures of the scene update's events — every reason
// an event records, and the JSON of its details. Private to engine/tracking.
// Contract: the texts are part of the output (history, export with provenance, tests read
// them): a change of a word here is a change of behaviour.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "engine/base/frame.h"
#include "engine/base/geometry.h"
#include "engine/similarity/lsf.h"
#include "engine/store/scene_graph.h"
#include "engine/tracking/tracked.h"

namespace lost3dsg {

//! `value` with `digits` decimals: "0.91".
std::string fixed(double value, int digits = 2);
//! "LSF 0.91 (label 1.00, colour 0.97, material -, description 0.78)"
std::string describe(const LsfComponents& c);

nlohmann::json box_json(const Box& box);
//! The LSF and each of its parts (null where unknown).
nlohmann::json components_json(const LsfComponents& c);
//! The scores an observation keeps of the node it was compared with.
MatchScore match_score(const LsfComponents& c);
//! The figures behind a decision's event: its LSF components, the distance between centres and
//! the detection's box.
nlohmann::json decision_figures(const Decision& decision, const Box& detection);

//! The reason of each event, in words.
namespace reasons {

// A spawn, by what the association found.
//! The paper's move: why the node matched by `c` leaves its place.
std::string paper_moved(const LsfComponents& c, double iou, double tracking_iou, double distance);
std::string replaced_by_new_node(const std::string& why);
std::string paper_replaces(std::int64_t old_id);
//! A far look-alike of the detection, with another as like it: no move.
std::string look_alike_spawn(std::int64_t matched_id, double distance, const LsfComponents& c,
                             std::int64_t other_id);
//! The look-alike's place is doubtful now.
std::string look_alike_seen(double distance, std::int64_t seq);
std::string best_unmatched(std::int64_t best_id, double distance, const LsfComponents& c);
std::string nothing_alike(Layer layer);
//! `reason`, after the pending detection of `seq` the spawn confirms.
std::string confirms(std::int64_t seq, std::optional<double> confidence, const std::string& reason);
//! Appended: a far node the spawn may be, moved.
std::string may_be_it_moved(std::int64_t far_id);

// A sighting of a node.
std::string seen_at_its_place(double distance, const LsfComponents& c);
std::string moved(double distance, const LsfComponents& c);
std::string seen_again(NodeState before, double distance, bool far, const LsfComponents& c);

// Absence.
std::string not_detected(int misses, std::int64_t seq, bool uncertain);
//! Appended: a node first seen since is like the missing one.
std::string like_first_seen_since(const LsfComponents& c);
std::string paper_volume(bool uncertain);
std::string surface_removed(std::int64_t surface_id);

// Re-identification.
//! Why a removed node is the live node `seen_id`: first described now (`first_description`) or
//! first seen `revisions_after` revisions after the removed node was last seen.
std::string removed_then_seen(std::int64_t seen_id, bool first_description,
                              std::int64_t revisions_after, const LsfComponents& c);
//! `why`, and node `twin_id`, seen `distance` away, is the same object.
std::string same_object_moved(const std::string& why, std::int64_t twin_id, double distance);
std::string merged_into(std::int64_t into_id);

// The map.
//! `room "kitchen"` or `surface "table 1"`, added (`is_new`) or replaced by the map.
std::string map_node(const Node& node, bool is_new);
std::string map_reparent();

}  // namespace reasons

}  // namespace lost3dsg
