// query/ast.h: the parsed form of a query (docs/query-language.md), independent of any database.
// A Query owns its tree; to_string() prints the canonical text, which parses back to an equal
// tree (the parser's fuzz target checks this round trip).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "query/error.h"

namespace lost3dsg::query {

//! What kind of node a phrase names ("objects", "surfaces", "rooms", "thing").
enum class NodeClass {
  kUnspecified,  //!< no class word: any layer
  kThing,        //!< thing, item, stuff, something: objects and surfaces, not rooms
  kObject,       //!< object(s): the object layer
  kSurface,      //!< surface(s), support(s): the support layer
  kRoom,         //!< room(s): the room layer
};

//! A state word in a phrase ("uncertain objects").
enum class StateFilter { kAny, kPersistent, kUncertain };

enum class Relation {
  kOn,      //!< on, on top of
  kIn,      //!< in, inside
  kNear,    //!< near, next to, beside, by, close to (within kNearDistance)
  kWithin,  //!< within D of
  kUnder,   //!< under, below, beneath, underneath
  kAbove,   //!< above, over
};

//! Box-to-box distance (metres) that "near" means.
inline constexpr double kNearDistance = 0.5;

struct Word {
  std::string text;  //!< lower-case, as typed (plural, suffixes kept: the scorer normalises)
  Span span;
};

struct Place;

//! Words naming nodes, e.g. "the red hammer with a scratched head on the kitchen table".
struct Phrase {
  std::vector<Word> words;       //!< content words in order; determiners and fillers dropped
  std::size_t detail_begin = 0;  //!< words[detail_begin..] came after "with": details of it
  NodeClass node_class = NodeClass::kUnspecified;
  StateFilter state = StateFilter::kAny;
  std::unique_ptr<Place> place;  //!< "on the kitchen table": narrows the candidates
  Span span;                     //!< the whole phrase, place included

  //! No words, class, state or place: matches every node.
  bool empty() const;
};

struct Place {
  Relation relation = Relation::kNear;
  double distance = kNearDistance;  //!< metres; kNear and kWithin only
  Phrase anchor;                    //!< what the candidates are on / in / near
};

//! A point in the scene's history.
struct TimeRef {
  enum class Kind {
    kHead,      //!< at head, now
    kRevision,  //!< at revision N
    kSeq,       //!< at seq N: right after the last frame with seq <= N
    kStamp,     //!< at 2026-12-13T10:00:00Z, at time 1765650000: last frame stamped <= T
    kAgo,       //!< 5 minutes ago: kStamp at (now - seconds)
  };
  Kind kind = Kind::kHead;
  std::int64_t number = 0;  //!< kRevision, kSeq
  double seconds = 0;       //!< kStamp: Unix seconds; kAgo: seconds before now
  std::string text;         //!< kStamp: the time as written ("2026-12-13T10:00Z", "1765650000")
  Span span;
};

enum class Form {
  kLocate,   //!< where is / find / what is on ...: ranked nodes
  kList,     //!< list objects / list red mugs: every match, unranked listing for class-only
  kCount,    //!< how many ... are there
  kHistory,  //!< history of ...: every version of the best candidates, with the events
  kChanges,  //!< changes since / between / at: events in a revision range
  kWhy,      //!< why was ... removed: the audit events of one kind
  kAsk,      //!< is there ..., is the ... on ...: yes or no, with the nodes that say so
};

//! Kinds of audit events a "why" asks about (the `events.kind` values of the schema; the
//! engine's own EventKind also has "map").
enum class WhyKind { kSpawn, kUpdate, kMove, kUncertain, kRecover, kRemove, kReparent };

struct Query {
  Form form = Form::kLocate;
  Phrase subject;                //!< every form but kChanges
  std::optional<TimeRef> at;     //!< as of; kChanges: the upper end (default head)
  std::optional<TimeRef> since;  //!< kChanges: lower end, exclusive; absent: the one revision `at`
  WhyKind why = WhyKind::kRemove;  //!< kWhy
};

const char* to_string(NodeClass node_class);
const char* to_string(StateFilter state);
const char* to_string(Relation relation);
const char* to_string(Form form);
//! The schema's name: "spawn", "update", "move", "uncertain", "recover", "remove", "reparent".
const char* to_string(WhyKind kind);

//! Canonical text: lower-case, no determiners, e.g. "where is red hammer on kitchen table at
//! revision 12". parse(to_string(q)) prints the same text again.
std::string to_string(const Query& query);
std::string to_string(const Phrase& phrase);
std::string to_string(const TimeRef& time);

}  // namespace lost3dsg::query
