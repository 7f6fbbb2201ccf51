// query/answer.h: the answer to one query, as typed values (the JSON and the table of
// query/format.h are two renderings of it). Every answer names the revision it answers for.
#pragma once

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/base/geometry.h"
#include "query/ast.h"
#include "query/phrase_scorer.h"

namespace lost3dsg::query {

//! Scores and distances as answers give them: rounded to 3 decimals.
inline double round3(double value) { return std::round(value * 1000.0) / 1000.0; }

//! A revision and the frame it follows (the last frame at or before it; none before the first).
struct RevisionRef {
  std::int64_t revision = 0;
  std::optional<std::int64_t> seq;
  std::optional<double> stamp;  //!< the frame's stamp, Unix seconds
};

//! A room or surface a node belongs to.
struct PlaceRef {
  std::int64_t id = 0;
  std::string label;
  std::optional<std::string> name;  //!< map name ("kitchen", "kitchen table")
  //! What people call it: the map name if it has one, else the label.
  const std::string& display() const { return name ? *name : label; }
};

//! How a node left the scene: its removal event.
struct Removal {
  std::int64_t revision = 0;
  std::optional<std::int64_t> seq;
  std::string reason;
};

//! A node as it was at the answer's revision, with how well it fits the question.
struct NodeHit {
  std::int64_t id = 0;
  std::string layer;  //!< "room", "support", "object"
  std::string label;
  std::optional<std::string> name, color, material, description;
  std::string state;  //!< "persistent", "uncertain"; "removed" for history and why
  Box box;
  double score = 1;  //!< in [0, 1], rounded to 3 decimals
  std::optional<PlaceRef> room, surface;
  std::optional<double> distance;         //!< near / within: box-to-box distance to the anchor, m
  std::optional<std::int64_t> anchor_id;  //!< the place node this hit relates to
  //! A locate's removed match (state "removed"): the removal; box, room and surface are where
  //! it was last seen, right before it.
  std::optional<Removal> removal;
};

//! The detection an event was decided on, with the similarity that decided it.
struct ObservationRef {
  std::int64_t id = 0;
  std::int64_t det_index = 0;
  std::string decision;
  std::string label;
  std::optional<std::string> color, material, description;
  std::optional<double> score, s_label, s_colour, s_material, s_description;  //!< LSF, components
};

//! One audit event.
// Its implicit move, of nlohmann::json too, is noexcept; clang-tidy 14 reads the json member's
// move as throwing.
// NOLINTNEXTLINE(bugprone-exception-escape)
struct EventEntry {
  std::int64_t id = 0;
  std::int64_t rev = 0;
  std::optional<std::int64_t> seq;
  std::optional<double> stamp;
  std::string kind;  //!< events.kind: spawn, update, move, uncertain, recover, remove, ...
  std::string reason;
  nlohmann::json details;  //!< the stored figures (parsed JSON), null if none
  std::optional<ObservationRef> observation;
};

//! One step of a node's history: the state that began at `rev` (or its removal), and why.
struct HistoryStep {
  std::int64_t rev = 0;
  std::optional<std::int64_t> seq;
  std::optional<double> stamp;
  std::optional<std::int64_t> until_rev;  //!< the state held until this revision; none: still
  std::string state;                      //!< persistent, uncertain, removed
  std::optional<Box> box;                 //!< none for "removed"
  std::string label;
  std::optional<std::string> color, material, description;
  std::optional<PlaceRef> room, surface;
  std::vector<EventEntry> events;  //!< the events of this node at `rev`
};

struct NodeHistory {
  NodeHit node;
  std::vector<HistoryStep> steps;  //!< oldest first
};

//! A "why" answer for one node: the events of the asked kind.
struct NodeAudit {
  NodeHit node;
  std::vector<EventEntry> events;
};

//! One change of the scene in a revision range, with the node's state right after it.
// NOLINTNEXTLINE(bugprone-exception-escape): as EventEntry, which it holds.
struct ChangeEntry {
  EventEntry event;
  std::int64_t node_id = 0;
  std::string layer, label;
  std::optional<std::string> name;
  std::optional<std::string> state;  //!< none: the node left the scene (removed)
  std::optional<Box> box;
};

struct Answer {
  std::string query;      //!< as asked
  std::string canonical;  //!< query/ast.h to_string()
  Form form = Form::kLocate;
  std::string scorer;
  RevisionRef revision;                  //!< the revision the answer is for
  std::optional<RevisionRef> since;      //!< kChanges: the exclusive lower end
  std::vector<NodeHit> results;          //!< kLocate, kList, kCount: ranked, best first
  std::optional<std::int64_t> count;     //!< kCount
  std::optional<bool> yes;               //!< kAsk: whether a node fits confidently
  std::vector<NodeHit> anchors;          //!< the nodes the subject's place was read as
  std::vector<NodeHistory> histories;    //!< kHistory
  std::vector<NodeAudit> audits;         //!< kWhy
  WhyKind why = WhyKind::kRemove;        //!< kWhy
  std::vector<ChangeEntry> changes;      //!< kChanges, oldest first
  std::vector<UnmatchedWord> unmatched;  //!< phrase words that fitted no node
  std::vector<std::string> notes;        //!< why an answer is empty, in words
};

}  // namespace lost3dsg::query
