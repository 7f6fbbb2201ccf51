#include "query/executor.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <set>
#include <stdexcept>

#include "engine/store/embedding_cache.h"
#include "engine/store/rows.h"
#include "query/parser.h"
#include "query/planner.h"

namespace lost3dsg::query {

namespace {

//! The other labels a node answers to: those of its label votes (node_attribute_votes) with at
//! least a third of the votes and two of them, beside the label the votes settled on. A detector
//! that calls one lunch box "tupperware" as often as "lunch box" names one thing by both; word
//! vectors put the two at 0.14. Head state: a past revision's scan reads today's votes.
class OtherLabels {
 public:
  explicit OtherLabels(Database& db)
      : stmt_(db.prepare(
            "SELECT value FROM node_attribute_votes WHERE node_id = ?1 AND attribute = 'label' "
            "AND value <> ?2 AND votes >= 2 AND votes * 3 >= (SELECT sum(votes) FROM "
            "node_attribute_votes WHERE node_id = ?1 AND attribute = 'label') ORDER BY value")) {}

  const std::vector<std::string>& of(std::int64_t node_id, std::string_view label) {
    stmt_.reset();
    stmt_.bind(1, node_id).bind(2, label);
    labels_.clear();
    while (stmt_.step()) labels_.push_back(stmt_.column_text(0));
    stmt_.reset();
    return labels_;
  }

 private:
  Statement stmt_;
  std::vector<std::string> labels_;
};

//! What another label of a node scores against the label itself: it counts, and ranks below it.
constexpr double kOtherLabel = 0.95;

}  // namespace

struct QueryEngine::State {
  std::vector<std::unique_ptr<PreparedPhrase>> phrases;  //!< by slot (kPhraseSlot)
  double floor = 0;  //!< scores below this may be cut short (the scorer's match threshold)
  std::unique_ptr<DescriptionVectors> vectors;  //!< when the scorer names a model
  std::unique_ptr<OtherLabels> other_labels;
};

namespace {

using nlohmann::json;

// ---- the SQL function ----

std::optional<std::string_view> text_arg(sqlite3_value* value) {
  if (sqlite3_value_type(value) == SQLITE_NULL) return std::nullopt;
  const auto* text = reinterpret_cast<const char*>(sqlite3_value_text(value));
  return std::string_view(text ? text : "", static_cast<std::size_t>(sqlite3_value_bytes(value)));
}

constexpr const char* kPhraseScore = "lost3dsg_phrase_score";
constexpr int kPhraseScoreArity = 7;

//! lost3dsg_phrase_score(slot, id, label, name, color, material, description): the prepared
//! phrase `slot` of the running query scores one row; slot NULL (no words) scores 1.
void phrase_score(sqlite3_context* context, int, sqlite3_value** argv) {
  if (sqlite3_value_type(argv[0]) == SQLITE_NULL) {
    sqlite3_result_double(context, 1.0);
    return;
  }
  auto* state = static_cast<QueryEngine::State*>(sqlite3_user_data(context));
  const sqlite3_int64 slot = sqlite3_value_int64(argv[0]);
  if (slot < 0 || static_cast<std::size_t>(slot) >= state->phrases.size()) {
    sqlite3_result_error(context, "lost3dsg_phrase_score: no such phrase in the running query", -1);
    return;
  }
  NodeText node;
  node.id = sqlite3_value_int64(argv[1]);
  node.vectors = state->vectors.get();
  node.label = text_arg(argv[2]).value_or("");
  node.name = text_arg(argv[3]);
  node.color = text_arg(argv[4]);
  node.material = text_arg(argv[5]);
  node.description = text_arg(argv[6]);
  try {
    PreparedPhrase& phrase = *state->phrases[static_cast<std::size_t>(slot)];
    double score = phrase.score(node, state->floor);
    if (score < kOtherLabel) {
      for (const std::string& label : state->other_labels->of(node.id, node.label)) {
        NodeText other = node;
        other.label = label;
        score = std::max(score, kOtherLabel * phrase.score(other, state->floor / kOtherLabel));
      }
    }
    sqlite3_result_double(context, score);
  } catch (const std::exception& error) {
    sqlite3_result_error(context, error.what(), -1);
  }
}

//! Description embeddings from node_embeddings, one primary-key lookup per node asked for.
class StoredVectors : public DescriptionVectors {
 public:
  StoredVectors(Database& db, std::string model)
      : stmt_(db.prepare("SELECT vector FROM node_embeddings WHERE node_id = ?1 AND model = ?2")),
        model_(std::move(model)) {}

  std::span<const float> find(std::int64_t node_id) override {
    stmt_.reset();
    stmt_.bind(1, node_id).bind(2, model_);
    vector_.clear();
    if (stmt_.step()) vector_ = from_blob(stmt_.column_blob(0));
    stmt_.reset();
    return vector_;
  }

 private:
  Statement stmt_;
  std::string model_;
  std::vector<float> vector_;
};

// ---- reading ----

using rows::read_box;

//! Reads label, colour, material, description (columns first .. first+3) and the box (the six
//! columns after them) into a NodeHit or a HistoryStep.
template <typename Attributes>
void read_attributes(const Statement& row, int first, Attributes& out) {
  out.label = row.column_text(first);
  out.color = row.column_optional_text(first + 1);
  out.material = row.column_optional_text(first + 2);
  out.description = row.column_optional_text(first + 3);
  out.box = read_box(row, first + 4);
}

double box_distance(const Box& a, const Box& b) {
  const Eigen::Vector3d gap =
      (a.min - b.max).cwiseMax(b.min - a.max).cwiseMax(Eigen::Vector3d::Zero());
  return gap.norm();
}

json parse_details(const std::optional<std::string>& text) {
  if (!text) return nullptr;
  json details = json::parse(*text, nullptr, false);
  return details.is_discarded() ? json(*text) : details;
}

//! Events columns shared by history, why and changes: e.id, e.rev, e.kind, e.reason,
//! e.details, r.seq, r.stamp, then the observation (o.*), NULL when none.
constexpr std::string_view kEventColumns =
    "e.id, e.rev, e.kind, e.reason, e.details, r.seq, r.stamp, o.id, o.det_index, o.decision, "
    "o.label, o.color, o.material, o.description, o.score, o.s_label, o.s_colour, o.s_material, "
    "o.s_description";
constexpr std::string_view kEventJoins =
    "LEFT JOIN revisions r ON r.rev = e.rev LEFT JOIN observations o ON o.id = e.observation_id";
constexpr int kEventColumnCount = 19;

EventEntry read_event(const Statement& row) {
  EventEntry event;
  event.id = row.column_int(0);
  event.rev = row.column_int(1);
  event.kind = row.column_text(2);
  event.reason = row.column_text(3);
  event.details = parse_details(row.column_optional_text(4));
  event.seq = row.column_optional_int(5);
  event.stamp = row.column_optional_double(6);
  if (!row.is_null(7)) {
    ObservationRef observation;
    observation.id = row.column_int(7);
    observation.det_index = row.column_int(8);
    observation.decision = row.column_text(9);
    observation.label = row.column_text(10);
    observation.color = row.column_optional_text(11);
    observation.material = row.column_optional_text(12);
    observation.description = row.column_optional_text(13);
    observation.score = row.column_optional_double(14);
    observation.s_label = row.column_optional_double(15);
    observation.s_colour = row.column_optional_double(16);
    observation.s_material = row.column_optional_double(17);
    observation.s_description = row.column_optional_double(18);
    event.observation = std::move(observation);
  }
  return event;
}

//! A candidate row of a NodeSelect, before ranking.
struct Candidate {
  NodeHit hit;
  double phrase_score = 1;
  std::optional<std::int64_t> parent_id;
};

//! The version of node `id` alive right after `revision` (score 1): one primary-key lookup.
//! nullopt when the node did not exist yet or had been removed.
std::optional<Candidate> version_at(Store& store, std::int64_t id, std::int64_t revision) {
  auto stmt = store.db().prepare_cached(
      "SELECT n.layer, n.name, v.state, v.parent_id, v.label, v.color, v.material, "
      "v.description, v.min_x, v.min_y, v.min_z, v.max_x, v.max_y, v.max_z, v.rev_to "
      "FROM node_versions v JOIN nodes n ON n.id = v.node_id "
      "WHERE v.node_id = ?1 AND v.rev_from <= ?2 ORDER BY v.rev_from DESC LIMIT 1");
  stmt.bind(1, id).bind(2, revision);
  if (!stmt.step() || stmt.column_int(14) <= revision) return std::nullopt;
  Candidate version;
  NodeHit& hit = version.hit;
  hit.id = id;
  hit.layer = stmt.column_text(0);
  hit.name = stmt.column_optional_text(1);
  hit.state = stmt.column_text(2);
  version.parent_id = stmt.column_optional_int(3);
  read_attributes(stmt, 4, hit);
  return version;
}

//! Rooms and surfaces of nodes at one revision (or the latest state), cached per query.
class Places {
 public:
  Places(Store& store, std::optional<std::int64_t> revision) : store_(store), revision_(revision) {}

  //! Fills hit.room and hit.surface from the node's parent chain.
  void resolve(NodeHit& hit, std::optional<std::int64_t> parent_id) {
    const Parent* parent = find(parent_id);
    if (hit.layer == "room" || parent == nullptr) return;
    if (parent->layer == "support" && hit.layer == "object") {
      hit.surface = parent->ref;
      const Parent* room = find(parent->parent_id);
      if (room != nullptr && room->layer == "room") hit.room = room->ref;
    } else if (parent->layer == "room") {
      hit.room = parent->ref;
    }
  }

  //! The same at another revision (history steps): a fresh lookup per call.
  static void resolve_at(Store& store, std::int64_t revision, NodeHit& hit,
                         std::optional<std::int64_t> parent_id) {
    Places places(store, revision);
    places.resolve(hit, parent_id);
  }

 private:
  struct Parent {
    std::string layer;
    PlaceRef ref;
    std::optional<std::int64_t> parent_id;
  };

  const Parent* find(std::optional<std::int64_t> id) {
    if (!id) return nullptr;
    auto it = cache_.find(*id);
    if (it == cache_.end()) it = cache_.emplace(*id, load(*id)).first;
    return it->second ? &*it->second : nullptr;
  }

  std::optional<Parent> load(std::int64_t id) {
    if (!revision_) {
      auto stmt = store_.db().prepare_cached(
          "SELECT layer, label, name, parent_id FROM nodes WHERE id = ?1");
      stmt.bind(1, id);
      if (!stmt.step()) return std::nullopt;
      return Parent{stmt.column_text(0),
                    {id, stmt.column_text(1), stmt.column_optional_text(2)},
                    stmt.column_optional_int(3)};
    }
    std::optional<Candidate> version = version_at(store_, id, *revision_);
    if (!version) return std::nullopt;
    NodeHit& hit = version->hit;
    return Parent{
        std::move(hit.layer), {id, std::move(hit.label), std::move(hit.name)}, version->parent_id};
  }

  Store& store_;
  std::optional<std::int64_t> revision_;
  std::map<std::int64_t, std::optional<Parent>> cache_;
};

//! Runs one query's plan.
class Run {
 public:
  Run(Store& store, const PhraseScorer& scorer, QueryEngine::State& state, const Plan& plan,
      const QueryOptions& options)
      : store_(store), scorer_(scorer), state_(state), plan_(plan), options_(options) {
    state_.phrases.clear();
    state_.floor = scorer.match_threshold();
    if (plan.form != Form::kChanges) assign_slots(plan.subject);
    if (plan.unfiltered) assign_slots(*plan.unfiltered);
    if (plan.removed) assign_slots(*plan.removed);
  }
  ~Run() { state_.phrases.clear(); }

  void answer(Answer& answer) {
    answer.revision = revision_ref(plan_.revision);
    switch (plan_.form) {
      case Form::kLocate:
      case Form::kList:
      case Form::kCount:
      case Form::kAsk:
        answer_nodes(answer);
        break;
      case Form::kHistory:
        answer_history(answer);
        break;
      case Form::kWhy:
        answer_why(answer);
        break;
      case Form::kChanges:
        answer_changes(answer);
        break;
    }
    if (!explained_) answer.unmatched = unmatched();
  }

 private:
  void assign_slots(const NodeSelect& select) {
    if (!select.phrase->words.empty()) {
      // Selects of one phrase (the live and the removed matches) share its prepared phrase, so
      // that a word any of them fitted is no unmatched word.
      auto prepared = std::find_if(slots_.begin(), slots_.end(), [&](const auto& slot) {
        return slot.first->phrase == select.phrase;
      });
      if (prepared != slots_.end()) {
        slots_[&select] = prepared->second;
        return;
      }
      slots_[&select] = static_cast<std::int64_t>(state_.phrases.size());
      state_.phrases.push_back(scorer_.prepare(*select.phrase));
    }
    if (select.place) assign_slots(select.place->anchor);
  }

  RevisionRef revision_ref(std::int64_t revision) {
    RevisionRef ref{revision, std::nullopt, std::nullopt};
    auto stmt = store_.db().prepare_cached(
        "SELECT seq, stamp FROM revisions WHERE kind = 'frame' AND rev <= ?1 ORDER BY rev DESC "
        "LIMIT 1");
    stmt.bind(1, revision);
    if (stmt.step()) {
      ref.seq = stmt.column_optional_int(0);
      ref.stamp = stmt.column_optional_double(1);
    }
    return ref;
  }

  //! Binds the parameters of `select` that do not depend on an anchor.
  void bind_common(Statement& stmt, const NodeSelect& select) {
    const auto uses = [&](Param param) {
      return std::find(select.sql.params.begin(), select.sql.params.end(), param) !=
             select.sql.params.end();
    };
    auto slot = slots_.find(&select);
    if (slot == slots_.end()) {
      stmt.bind_null(kPhraseSlot);
    } else {
      stmt.bind(kPhraseSlot, slot->second);
      executed_.insert(slot->second);
    }
    const auto layer = [&](Param param, bool allowed, const char* name) {
      if (allowed) {
        stmt.bind(param, name);
      } else {
        stmt.bind_null(param);
      }
    };
    layer(kLayerRoom, select.layers.room, "room");
    layer(kLayerSupport, select.layers.support, "support");
    layer(kLayerObject, select.layers.object, "object");
    if (select.state) {
      stmt.bind(kState, *select.state);
    } else {
      stmt.bind_null(kState);
    }
    if (uses(kRevision)) stmt.bind(kRevision, plan_.revision);
    if (uses(kEventKind)) stmt.bind(kEventKind, to_string(*select.having_event));
  }

  void bind_place(Statement& stmt, const NodeSelect& select, const NodeHit& anchor) {
    const PlaceStep& place = *select.place;
    const PlaceBounds b = place_bounds(place.relation, place.distance, anchor.box);
    stmt.bind(kAnchorId, anchor.id);
    if (place.relation == Relation::kOn || place.relation == Relation::kIn) {
      stmt.bind(kParentId, anchor.id);
    } else {
      stmt.bind_null(kParentId);
    }
    stmt.bind(kFootX0, b.foot_x0).bind(kFootX1, b.foot_x1);
    stmt.bind(kFootY0, b.foot_y0).bind(kFootY1, b.foot_y1);
    stmt.bind(kMinZ0, b.min_z0).bind(kMinZ1, b.min_z1);
    stmt.bind(kCentreZ0, b.centre_z0).bind(kCentreZ1, b.centre_z1);
    stmt.bind(kDistance2, b.distance2);
    stmt.bind(kAnchorX0, anchor.box.min.x()).bind(kAnchorY0, anchor.box.min.y());
    stmt.bind(kAnchorZ0, anchor.box.min.z()).bind(kAnchorX1, anchor.box.max.x());
    stmt.bind(kAnchorY1, anchor.box.max.y()).bind(kAnchorZ1, anchor.box.max.z());
    if (select.access == Access::kHead) {
      stmt.bind(kBoxX0, b.search.min.x()).bind(kBoxX1, b.search.max.x());
      stmt.bind(kBoxY0, b.search.min.y()).bind(kBoxY1, b.search.max.y());
      stmt.bind(kBoxZ0, b.search.min.z()).bind(kBoxZ1, b.search.max.z());
    }
  }

  //! Steps `stmt`, keeping rows whose phrase score reaches the threshold (all without words).
  void collect(Statement& stmt, const NodeSelect& select, std::vector<Candidate>& out) {
    const bool scored = slots_.count(&select) > 0;
    const double threshold = scorer_.match_threshold();
    while (stmt.step()) {
      const double score = stmt.column_double(kColScore);
      if (scored && score < threshold) continue;
      Candidate candidate;
      NodeHit& hit = candidate.hit;
      hit.id = stmt.column_int(kColId);
      hit.layer = stmt.column_text(kColLayer);
      hit.name = stmt.column_optional_text(kColName);
      hit.state = stmt.column_text(kColState);
      candidate.parent_id = stmt.column_optional_int(kColParent);
      static_assert(kColColor == kColLabel + 1 && kColMaterial == kColLabel + 2 &&
                    kColDescription == kColLabel + 3 && kColMinX == kColLabel + 4);
      read_attributes(stmt, kColLabel, hit);
      candidate.phrase_score = score;
      hit.score = score;
      out.push_back(std::move(candidate));
    }
  }

  //! Best first: rounded score, then node id. Sorts keys, then moves each candidate once.
  static void rank(std::vector<Candidate>& candidates) {
    struct Key {
      double score;
      std::int64_t id;
      std::size_t index;
    };
    std::vector<Key> keys;
    keys.reserve(candidates.size());
    for (std::size_t i = 0; i < candidates.size(); ++i) {
      candidates[i].hit.score = round3(candidates[i].hit.score);
      keys.push_back({candidates[i].hit.score, candidates[i].hit.id, i});
    }
    std::sort(keys.begin(), keys.end(), [](const Key& a, const Key& b) {
      return a.score != b.score ? a.score > b.score : a.id < b.id;
    });
    std::vector<Candidate> ranked;
    ranked.reserve(candidates.size());
    for (const Key& key : keys) ranked.push_back(std::move(candidates[key.index]));
    candidates = std::move(ranked);
  }

  //! Every candidate of `select`, ranked best first; when none, those of the phrase's looser
  //! reading, if it has one.
  std::vector<Candidate> select_nodes(const NodeSelect& select,
                                      std::vector<NodeHit>* anchors_out = nullptr) {
    std::vector<Candidate> candidates = scan_nodes(select, anchors_out);
    auto slot = slots_.find(&select);
    if (candidates.empty() && slot != slots_.end() &&
        state_.phrases[static_cast<std::size_t>(slot->second)]->widen())
      candidates = scan_nodes(select, anchors_out);
    return candidates;
  }

  std::vector<Candidate> scan_nodes(const NodeSelect& select, std::vector<NodeHit>* anchors_out) {
    std::vector<Candidate> candidates;
    Statement stmt = store_.db().prepare(select.sql.text);
    bind_common(stmt, select);
    if (!select.place) {
      collect(stmt, select, candidates);
      rank(candidates);
      return candidates;
    }
    const std::vector<NodeHit> anchors = choose_anchors(select_nodes(select.place->anchor));
    if (anchors_out != nullptr) *anchors_out = anchors;
    const PlaceStep& place = *select.place;
    std::map<std::int64_t, Candidate> best;  // a node near two anchors counts once, at its best
    for (const NodeHit& anchor : anchors) {
      std::vector<Candidate> rows;
      bind_place(stmt, select, anchor);
      collect(stmt, select, rows);
      stmt.reset();
      for (Candidate& row : rows) {
        double proximity = 1;
        if (place.relation == Relation::kNear || place.relation == Relation::kWithin) {
          row.hit.distance = round3(box_distance(row.hit.box, anchor.box));
          proximity = place.distance > 0 ? 1.0 - 0.5 * *row.hit.distance / place.distance : 1.0;
        }
        row.hit.anchor_id = anchor.id;
        row.hit.score = row.phrase_score * anchor.score * proximity;
        auto it = best.find(row.hit.id);
        if (it == best.end()) {
          best.emplace(row.hit.id, std::move(row));
        } else if (row.hit.score > it->second.hit.score) {
          it->second = std::move(row);
        }
      }
    }
    for (auto& [id, candidate] : best) candidates.push_back(std::move(candidate));
    rank(candidates);
    return candidates;
  }

  static std::vector<NodeHit> choose_anchors(const std::vector<Candidate>& ranked) {
    std::vector<NodeHit> anchors;
    for (const Candidate& candidate : ranked) {
      if (anchors.size() >= kMaxAnchors ||
          candidate.hit.score < ranked.front().hit.score - kAnchorMargin)
        break;
      anchors.push_back(candidate.hit);
    }
    return anchors;
  }

  //! The places of the final hits (rooms and surfaces at the answer's revision).
  void place_hits(std::vector<Candidate>& candidates, std::vector<NodeHit>& out) {
    Places places(store_, plan_.access == Access::kHead
                              ? std::nullopt
                              : std::optional<std::int64_t>(plan_.revision));
    out.reserve(out.size() + candidates.size());
    for (Candidate& candidate : candidates) {
      places.resolve(candidate.hit, candidate.parent_id);
      out.push_back(std::move(candidate.hit));
    }
  }

  void answer_nodes(Answer& answer) {
    std::vector<Candidate> candidates = select_nodes(plan_.subject, &answer.anchors);
    const bool ranked = !plan_.subject.phrase->words.empty();
    if (plan_.form == Form::kCount || plan_.form == Form::kAsk) {
      if (ranked) {
        const double threshold = scorer_.count_threshold();
        std::erase_if(candidates, [&](const Candidate& c) { return c.phrase_score < threshold; });
      }
      if (plan_.form == Form::kCount) answer.count = static_cast<std::int64_t>(candidates.size());
      if (plan_.form == Form::kAsk) answer.yes = !candidates.empty();
    } else if (plan_.form == Form::kList && ranked) {
      // "show me the red mugs": a list names what it wants; a mug of another colour is no
      // lower-ranked answer there, as it is for "where is the red mug".
      PreparedPhrase& phrase = *state_.phrases[static_cast<std::size_t>(slots_.at(&plan_.subject))];
      std::erase_if(candidates, [&](const Candidate& c) { return phrase.contradicts(text_of(c)); });
    } else if (plan_.form == Form::kLocate && ranked && candidates.size() > options_.limit) {
      candidates.resize(options_.limit);
    }
    place_hits(candidates, answer.results);
    if (plan_.removed && answer.results.size() < options_.limit) add_removed(answer.results);
  }

  //! The removed matches of a locate, after the live ones: each with its removal and where it
  //! was last seen.
  void add_removed(std::vector<NodeHit>& out) {
    for (Candidate& candidate : select_nodes(*plan_.removed)) {
      if (out.size() >= options_.limit) break;
      const std::vector<EventEntry> removals = events_of(candidate.hit.id, WhyKind::kRemove);
      if (removals.empty()) continue;
      const EventEntry& last = removals.back();
      NodeHit hit = std::move(candidate.hit);
      hit.state = "removed";
      hit.removal = Removal{last.rev, last.seq, last.reason};
      if (std::optional<Candidate> seen = version_at(store_, hit.id, last.rev - 1)) {
        hit.box = seen->hit.box;
        Places::resolve_at(store_, last.rev - 1, hit, seen->parent_id);
      }
      out.push_back(std::move(hit));
    }
  }

  //! A candidate's texts as the phrase scorers read them (views into the candidate).
  NodeText text_of(const Candidate& candidate) const {
    const NodeHit& hit = candidate.hit;
    NodeText node;
    node.id = hit.id;
    node.vectors = state_.vectors.get();
    node.label = hit.label;
    node.name = hit.name;
    node.color = hit.color;
    node.material = hit.material;
    node.description = hit.description;
    return node;
  }

  //! The best candidates of a history or why, with their state at the answer's revision.
  std::vector<NodeHit> audit_subjects() {
    std::vector<Candidate> candidates = select_nodes(plan_.subject, nullptr);
    // A phrase's best candidates (a history of "the mug"); a class alone ("why were objects
    // removed") asks about every node of it, as many as a ranked answer shows.
    const std::size_t most =
        plan_.subject.phrase->words.empty() ? options_.limit : options_.audit_limit;
    if (candidates.size() > most) candidates.resize(most);
    std::vector<NodeHit> hits;
    Places places(store_, plan_.revision);
    for (Candidate& candidate : candidates) {
      NodeHit& hit = candidate.hit;
      if (std::optional<Candidate> alive = version_at(store_, hit.id, plan_.revision)) {
        hit.state = alive->hit.state;
        hit.box = alive->hit.box;
        places.resolve(hit, candidate.parent_id);
      } else {
        hit.state = "removed";
      }
      hits.push_back(std::move(hit));
    }
    return hits;
  }

  std::vector<EventEntry> events_of(std::int64_t node_id, std::optional<WhyKind> kind) {
    std::string sql = "SELECT " + std::string(kEventColumns) + " FROM events e " +
                      std::string(kEventJoins) + " WHERE e.node_id = ?1 AND e.rev <= ?2";
    if (kind) sql += " AND e.kind = ?3";
    sql += " ORDER BY e.rev, e.id";
    Statement stmt = store_.db().prepare(sql);
    stmt.bind(1, node_id).bind(2, plan_.revision);
    if (kind) stmt.bind(3, to_string(*kind));
    std::vector<EventEntry> events;
    while (stmt.step()) events.push_back(read_event(stmt));
    return events;
  }

  void answer_history(Answer& answer) {
    for (NodeHit& node : audit_subjects()) {
      NodeHistory history;
      auto stmt = store_.db().prepare(
          "SELECT v.rev_from, v.rev_to, v.state, v.parent_id, v.label, v.color, v.material, "
          "v.description, v.min_x, v.min_y, v.min_z, v.max_x, v.max_y, v.max_z, r.seq, r.stamp "
          "FROM node_versions v LEFT JOIN revisions r ON r.rev = v.rev_from "
          "WHERE v.node_id = ?1 AND v.rev_from <= ?2 ORDER BY v.rev_from");
      stmt.bind(1, node.id).bind(2, plan_.revision);
      std::optional<std::int64_t> ended;  // rev_to of the previous version, if it ended
      while (stmt.step()) {
        HistoryStep step;
        step.rev = stmt.column_int(0);
        if (ended && *ended < step.rev) history.steps.push_back(removal_step(*ended, history));
        const std::int64_t rev_to = stmt.column_int(1);
        if (rev_to <= plan_.revision) step.until_rev = rev_to;
        ended = step.until_rev;
        step.state = stmt.column_text(2);
        read_attributes(stmt, 4, step);
        step.seq = stmt.column_optional_int(14);
        step.stamp = stmt.column_optional_double(15);
        NodeHit where;
        where.layer = node.layer;
        Places::resolve_at(store_, step.rev, where, stmt.column_optional_int(3));
        step.room = where.room;
        step.surface = where.surface;
        history.steps.push_back(std::move(step));
      }
      if (ended) history.steps.push_back(removal_step(*ended, history));
      // Every event belongs to the step that began at its revision (or the last one before).
      for (EventEntry& event : events_of(node.id, std::nullopt)) {
        auto step = std::find_if(history.steps.rbegin(), history.steps.rend(),
                                 [&](const HistoryStep& s) { return s.rev <= event.rev; });
        if (step != history.steps.rend()) step->events.push_back(std::move(event));
      }
      history.node = std::move(node);
      answer.histories.push_back(std::move(history));
    }
  }

  HistoryStep removal_step(std::int64_t rev, const NodeHistory& history) {
    HistoryStep step;
    step.rev = rev;
    step.state = "removed";
    const RevisionRef ref = revision_ref_exact(rev);
    step.seq = ref.seq;
    step.stamp = ref.stamp;
    if (!history.steps.empty()) step.label = history.steps.back().label;
    return step;
  }

  RevisionRef revision_ref_exact(std::int64_t rev) {
    auto stmt = store_.db().prepare_cached("SELECT seq, stamp FROM revisions WHERE rev = ?1");
    stmt.bind(1, rev);
    RevisionRef ref{rev, std::nullopt, std::nullopt};
    if (stmt.step()) {
      ref.seq = stmt.column_optional_int(0);
      ref.stamp = stmt.column_optional_double(1);
    }
    return ref;
  }

  void answer_why(Answer& answer) {
    answer.why = *plan_.why;
    for (NodeHit& node : audit_subjects()) {
      NodeAudit audit;
      audit.events = events_of(node.id, plan_.why);
      audit.node = std::move(node);
      answer.audits.push_back(std::move(audit));
    }
    if (!answer.audits.empty()) return;
    // Nothing had such an event: say whether the phrase fits nodes at all (then its words are
    // not unknown, they just name nodes this never happened to).
    const std::size_t fitting = select_nodes(*plan_.unfiltered).size();
    if (fitting == 0) return;
    const std::string kind = to_string(*plan_.why);
    const bool vowel = kind.find_first_of("aeiou") == 0;
    answer.notes.push_back(std::to_string(fitting) + (fitting == 1 ? " node fits" : " nodes fit") +
                           " the phrase, but none had " + (vowel ? "an " : "a ") + kind +
                           " event up to revision " + std::to_string(plan_.revision));
    explained_ = true;
  }

  void answer_changes(Answer& answer) {
    answer.since = revision_ref(*plan_.since);
    Statement stmt = store_.db().prepare(
        "SELECT " + std::string(kEventColumns) +
        ", e.node_id, n.layer, n.name, coalesce(v.label, n.label), v.state, v.min_x, v.min_y, "
        "v.min_z, v.max_x, v.max_y, v.max_z FROM events e JOIN nodes n ON n.id = e.node_id " +
        std::string(kEventJoins) +
        " LEFT JOIN node_versions v ON v.node_id = e.node_id AND v.rev_from = e.rev "
        "WHERE e.rev > ?1 AND e.rev <= ?2 ORDER BY e.rev, e.id");
    stmt.bind(1, *plan_.since).bind(2, plan_.revision);
    constexpr int c = kEventColumnCount;
    while (stmt.step()) {
      ChangeEntry change;
      change.event = read_event(stmt);
      change.node_id = stmt.column_int(c);
      change.layer = stmt.column_text(c + 1);
      change.name = stmt.column_optional_text(c + 2);
      change.label = stmt.column_text(c + 3);
      change.state = stmt.column_optional_text(c + 4);
      if (change.state) change.box = read_box(stmt, c + 5);
      answer.changes.push_back(std::move(change));
    }
  }

  //! Words no scored node fitted, with the nearest word the database has.
  std::vector<UnmatchedWord> unmatched() {
    std::vector<UnmatchedWord> words;
    std::set<std::string> seen;
    for (std::int64_t slot : executed_)
      for (UnmatchedWord& word : state_.phrases[static_cast<std::size_t>(slot)]->unmatched())
        if (seen.insert(word.word).second) words.push_back(std::move(word));
    if (words.empty()) return words;
    std::set<std::string> vocabulary;
    auto stmt = store_.db().prepare(
        "SELECT label FROM nodes UNION SELECT name FROM nodes UNION SELECT color FROM nodes "
        "UNION SELECT material FROM nodes UNION SELECT description FROM nodes");
    while (stmt.step()) {
      if (stmt.is_null(0)) continue;
      std::string word;
      for (char c : stmt.column_text(0) + " ") {
        if (std::isalnum(static_cast<unsigned char>(c)) || c == '-' ||
            static_cast<unsigned char>(c) >= 0x80) {
          word += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
        } else if (!word.empty()) {
          vocabulary.insert(word);
          word.clear();
        }
      }
    }
    for (UnmatchedWord& word : words) {
      std::size_t best = std::string::npos;
      for (const std::string& known : vocabulary) {
        const std::size_t distance = edit_distance(word.word, known);
        const std::size_t allowed = std::max<std::size_t>(1, word.word.size() / 3);
        if (distance <= allowed && distance < best && distance > 0) {
          best = distance;
          word.suggestion = known;
        }
      }
    }
    return words;
  }

  Store& store_;
  const PhraseScorer& scorer_;
  QueryEngine::State& state_;
  const Plan& plan_;
  const QueryOptions& options_;
  std::map<const NodeSelect*, std::int64_t> slots_;
  std::set<std::int64_t> executed_;  //!< slots whose phrase scored rows
  bool explained_ = false;           //!< a note already says why nothing was found
};

PlanOptions plan_options(const QueryOptions& options) {
  return PlanOptions{options.at, options.now, options.force_versions};
}

}  // namespace

QueryEngine::QueryEngine(Store& store, const PhraseScorer& scorer)
    : store_(store), scorer_(scorer), state_(std::make_unique<State>()) {
  if (const std::optional<std::string> model = scorer_.description_model())
    state_->vectors = std::make_unique<StoredVectors>(store_.db(), *model);
  state_->other_labels = std::make_unique<OtherLabels>(store_.db());
  store_.db().define_function(kPhraseScore, kPhraseScoreArity, phrase_score, state_.get());
}

QueryEngine::~QueryEngine() { store_.db().remove_function(kPhraseScore, kPhraseScoreArity); }

Answer QueryEngine::ask(std::string_view text, const QueryOptions& options) {
  const Query query = parse(text);
  return ask(query, text, options);
}

Answer QueryEngine::ask(const Query& query, std::string_view text, const QueryOptions& options) {
  ReadTransaction snapshot(store_.db());
  const Plan plan = make_plan(query, store_, plan_options(options));
  Answer answer;
  answer.query = std::string(text);
  answer.canonical = to_string(query);
  answer.form = query.form;
  answer.scorer = scorer_.name();
  Run run(store_, scorer_, *state_, plan, options);
  run.answer(answer);
  if (query.form == Form::kAsk && !*answer.yes && query.subject.place &&
      !query.subject.words.empty())
    add_where_instead(query, options, answer);
  return answer;
}

void QueryEngine::add_where_instead(const Query& query, const QueryOptions& options,
                                    Answer& answer) {
  // "is the banana on the shelf": no; the evidence is where the banana is instead.
  Query where;
  where.form = Form::kLocate;
  where.subject.words = query.subject.words;
  where.subject.detail_begin = query.subject.detail_begin;
  where.subject.node_class = query.subject.node_class;
  where.subject.state = query.subject.state;
  where.at = query.at;
  const Plan plan = make_plan(where, store_, plan_options(options));
  Answer elsewhere;
  Run run(store_, scorer_, *state_, plan, options);
  run.answer(elsewhere);
  if (elsewhere.results.empty()) return;
  answer.results = std::move(elsewhere.results);
  answer.unmatched = std::move(elsewhere.unmatched);
  const Place& place = *query.subject.place;
  answer.notes.push_back("nothing fits '" + to_string(where.subject) + "' " +
                         to_string(place.relation) + " " + to_string(place.anchor) +
                         "; the results are where it is instead");
}

std::optional<NodeHit> QueryEngine::node_at(std::int64_t id, std::int64_t revision) {
  ReadTransaction snapshot(store_.db());
  std::optional<Candidate> version = version_at(store_, id, revision);
  if (!version) return std::nullopt;
  Places places(store_, revision);
  places.resolve(version->hit, version->parent_id);
  return std::move(version->hit);
}

std::string QueryEngine::explain(std::string_view text, const QueryOptions& options) {
  const Query query = parse(text);
  ReadTransaction snapshot(store_.db());
  const Plan plan = make_plan(query, store_, plan_options(options));
  std::string out = "canonical: " + to_string(query) + "\nscorer: " + scorer_.name() + "\n";
  for (const Phrase* phrase = &query.subject; phrase != nullptr;
       phrase = phrase->place ? &phrase->place->anchor : nullptr) {
    if (query.form == Form::kChanges) break;
    if (!phrase->words.empty())
      out += "phrase '" + to_string(*phrase) + "': " + scorer_.prepare(*phrase)->interpretation() +
             "\n";
  }
  return out + plan.describe();
}

}  // namespace lost3dsg::query
