// query/executor.h: answers query text against a Store: parse (query/parser.h), plan
// (query/planner.h), run every step inside one read transaction (a consistent snapshot while
// another process writes, WAL), rank, and resolve each hit's room and surface at the answer's
// revision.
// Contract: a query never writes (the engine only runs the planner's SELECTs; open the Store
// read-only to make that a guarantee of SQLite's too). Deterministic for a given database,
// scorer and QueryOptions::now: scores are rounded to 3 decimals, ties broken by node id.
// Errors: QueryError for text that does not parse or times that do not resolve (with the span
// to point at); SqliteError when the database fails.
// Thread safety: like the Store it runs on, one thread at a time.
#pragma once

#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "engine/store/store.h"
#include "query/answer.h"
#include "query/ast.h"
#include "query/phrase_scorer.h"

namespace lost3dsg::query {

struct QueryOptions {
  std::optional<TimeRef> at;    //!< the time when the text has no time clause (--at-seq)
  std::optional<double> now;    //!< Unix seconds "ago" counts from; none: the wall clock
  std::size_t limit = 10;       //!< most hits of a ranked question ("where is ...")
  std::size_t audit_limit = 3;  //!< most nodes a history or why of a phrase answers about (a
                                //!< class alone, "why were objects removed": `limit`)
  bool force_versions = false;  //!< read node_versions even at head (tests compare paths)
};

class QueryEngine {
 public:
  //! Registers the SQL function lost3dsg_phrase_score() on the store's connection; `store` and
  //! `scorer` must outlive the engine. One engine per connection at a time; construct and destroy
  //! it while no statement of the connection is running (SQLite refuses to change functions then).
  QueryEngine(Store& store, const PhraseScorer& scorer);
  ~QueryEngine();
  QueryEngine(const QueryEngine&) = delete;
  QueryEngine& operator=(const QueryEngine&) = delete;

  //! Parses and answers `text`.
  Answer ask(std::string_view text, const QueryOptions& options = {});
  //! Answers an already parsed query; `text` is reported as the query asked.
  Answer ask(const Query& query, std::string_view text, const QueryOptions& options = {});
  //! Where node `id` was right after `revision` (any revision, the head too): its state, box,
  //! attributes, room and surface then, with score 1. nullopt when the node did not exist yet
  //! or had been removed by then. One primary-key lookup (and one per room or surface).
  std::optional<NodeHit> node_at(std::int64_t id, std::int64_t revision);
  //! The plan of `text` and how the scorer reads each phrase, without running it.
  std::string explain(std::string_view text, const QueryOptions& options = {});

  struct State;  //!< scoring context shared with the SQL function (executor.cpp)

 private:
  //! A "no" to a yes/no question with a place: the phrase's matches wherever they are.
  void add_where_instead(const Query& query, const QueryOptions& options, Answer& answer);

  Store& store_;
  const PhraseScorer& scorer_;
  std::unique_ptr<State> state_;
};

}  // namespace lost3dsg::query
