// query/planner.h: from a parsed Query to a Plan: the revision it answers for, how node states
// at that revision are read (access path), and the parameterised SQL of every step. SQL text is
// assembled from fixed fragments chosen by the shape of the query; every value (revision,
// boxes, layers, words) is bound as a parameter, never spliced into the text.
// Geometry of the relations (docs/query-language.md, "Places"): on, in, under, above, near and
// within are exact predicates on the stored boxes, evaluated in SQL; at the head revision the
// R*Tree `node_boxes` supplies the candidates.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine/base/geometry.h"
#include "engine/store/store.h"
#include "query/ast.h"

namespace lost3dsg::query {

//! How the states of nodes at the answer's revision are read.
enum class Access {
  kHead,            //!< `nodes` (current state) and the R*Tree: the revision is the head
  kVersionsAlive,   //!< node_versions_alive (rev_to, rev_from): few versions ended after R
  kVersionsByNode,  //!< per node, its last version started at or before R (PK lookup): old R
  kAllNodes,        //!< `nodes`, removed ones too (history, why): latest attributes
};
const char* to_string(Access access);

//! Positions of the bound parameters (?N) in the SQL of a NodeSelect.
enum Param : int {
  kPhraseSlot = 1,  //!< which prepared phrase scores the rows (NULL: no words, score 1)
  kLayerRoom,       //!< 'room' or NULL
  kLayerSupport,    //!< 'support' or NULL
  kLayerObject,     //!< 'object' or NULL
  kState,           //!< 'persistent', 'uncertain' or NULL (either)
  kRevision,
  kEventKind,  //!< why: the kind of event the node must have had
  kAnchorId,   //!< place: the anchor itself is never a candidate
  kParentId,   //!< place: children of the anchor (on, in) or NULL
  kFootX0,
  kFootX1,
  kFootY0,
  kFootY1,  //!< the candidate's centre lies over this footprint
  kMinZ0,
  kMinZ1,  //!< its bottom lies in [kMinZ0, kMinZ1]
  kCentreZ0,
  kCentreZ1,   //!< its centre height lies in [kCentreZ0, kCentreZ1]
  kDistance2,  //!< squared box-to-box distance to the anchor at most
  kAnchorX0,
  kAnchorY0,
  kAnchorZ0,
  kAnchorX1,
  kAnchorY1,
  kAnchorZ1,
  kBoxX0,
  kBoxX1,
  kBoxY0,
  kBoxY1,
  kBoxZ0,
  kBoxZ1,  //!< R*Tree search box (head only)
};

//! A statement and the parameters its text uses.
struct Sql {
  std::string text;
  std::vector<Param> params;
};

//! The bound values of a place predicate for one anchor box.
struct PlaceBounds {
  double foot_x0, foot_x1, foot_y0, foot_y1;
  double min_z0, min_z1;
  double centre_z0, centre_z1;
  double distance2;
  Box search;  //!< a box every candidate's box overlaps (the R*Tree filter)
};
//! The predicate `relation` (with `distance` for near/within) means around `anchor`.
PlaceBounds place_bounds(Relation relation, double distance, const Box& anchor);
//! Tolerances of the relations, metres.
inline constexpr double kOnBelow = 0.05;      //!< on: bottom at most this below the anchor's top
inline constexpr double kOnAbove = 0.10;      //!< on: bottom at most this above the anchor's top
inline constexpr double kUnderMargin = 0.05;  //!< under: centre at least this below the top

//! Which layers a select admits.
struct LayerSet {
  bool room = false, support = false, object = false;
};

struct PlaceStep;

//! Candidate nodes for one phrase: the phrase's words score them, its class, state and place
//! filter them.
struct NodeSelect {
  const Phrase* phrase = nullptr;  //!< owned by the Query, which must outlive the plan
  LayerSet layers;
  std::optional<std::string> state;     //!< bound to kState
  std::optional<WhyKind> having_event;  //!< why: only nodes that had such an event
  bool removed_only = false;            //!< kAllNodes: only nodes removed by the revision
  Access access = Access::kHead;
  std::unique_ptr<PlaceStep> place;
  Sql sql;  //!< columns: see kNodeColumns in planner.cpp
};

struct PlaceStep {
  Relation relation = Relation::kNear;
  double distance = kNearDistance;
  NodeSelect anchor;
};

//! Most anchors a place is read as ("on the table" with several tables), best first.
inline constexpr std::size_t kMaxAnchors = 50;
//! Anchors scoring within this of the best anchor are all kept.
inline constexpr double kAnchorMargin = 0.1;

struct Plan {
  Form form = Form::kLocate;
  std::int64_t revision = 0;               //!< the answer is for this revision
  std::optional<std::int64_t> since;       //!< kChanges: exclusive lower end
  Access access = Access::kHead;           //!< how states at `revision` are read
  NodeSelect subject;                      //!< all forms but kChanges
  std::optional<WhyKind> why;              //!< kWhy
  std::unique_ptr<NodeSelect> unfiltered;  //!< kWhy: the subject without the event filter
  //! kLocate of a phrase with words and no place: the nodes removed by `revision` that fit it,
  //! answered after the live ones ("removed at revision 74: ...; last seen on the shelf").
  std::unique_ptr<NodeSelect> removed;
  //! Multi-line description: revision, access path, each step's SQL.
  std::string describe() const;
};

struct PlanOptions {
  std::optional<TimeRef> default_at;  //!< used when the query has no time clause
  std::optional<double> now;          //!< Unix seconds for "ago"; none: the wall clock
  bool force_versions = false;        //!< read node_versions even at head (tests compare)
};

//! Resolves the query's times against `store` and plans every step. Throws QueryError (with
//! the span of the time clause) for a revision that does not exist, or a seq or time before
//! the first frame; SqliteError if the database fails.
Plan make_plan(const Query& query, Store& store, const PlanOptions& options);

//! The revision an "at" clause means in `store` (same rules and errors as make_plan).
std::int64_t resolve_time(const TimeRef& time, Store& store, std::optional<double> now);

//! Columns of every NodeSelect's rows, in order.
enum NodeColumn : int {
  kColId,
  kColLayer,
  kColName,
  kColState,
  kColParent,
  kColLabel,
  kColColor,
  kColMaterial,
  kColDescription,
  kColMinX,
  kColMinY,
  kColMinZ,
  kColMaxX,
  kColMaxY,
  kColMaxZ,
  kColScore,
};

}  // namespace lost3dsg::query
