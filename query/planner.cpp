#include "query/planner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <string_view>

#include "engine/store/rows.h"
#include "query/error.h"
#include "query/format.h"

namespace lost3dsg::query {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// ---- SQL fragments. "P." is the alias that carries the state and box of the version read:
// `n` (nodes) or `v` (node_versions); it is substituted from a fixed table, never from input.

// The columns rows::read_node() reads up to max_z, identity from `n` and state from P, then the
// phrase's score.
const std::string kNodeColumns =
    "SELECT P.ID, n.layer, n.name, " + rows::node_state_columns("P.") +
    ", lost3dsg_phrase_score(?1, P.ID, P.label, n.name, P.color, P.material, P.description) ";

constexpr std::string_view kFromHead = "FROM nodes n WHERE n.state IN ('persistent', 'uncertain')";
// Candidates of a place at head: boxes the R*Tree finds around the anchor, and the anchor's
// children (which "on" and "in" accept whatever their boxes).
constexpr std::string_view kFromHeadPlace =
    "FROM (SELECT node_id AS id FROM node_boxes WHERE max_x >= ?25 AND min_x <= ?26 AND "
    "max_y >= ?27 AND min_y <= ?28 AND max_z >= ?29 AND min_z <= ?30 "
    "UNION SELECT id FROM nodes WHERE parent_id = ?9) c "
    "CROSS JOIN nodes n ON n.id = c.id WHERE n.state IN ('persistent', 'uncertain')";
constexpr std::string_view kFromAllNodes = "FROM nodes n WHERE n.created_rev <= ?6";

// A node gone at the revision: no version of it alive there (removed by then and not back by
// then; a node removed for one frame and recovered in the next is gone at that frame only). The
// first term only skips the lookup: a node live now and unchanged since the revision was live.
constexpr std::string_view kRemovedFilter =
    " AND (n.state = 'removed' OR n.updated_rev > ?6) AND NOT EXISTS (SELECT 1 FROM "
    "node_versions w WHERE w.node_id = n.id AND w.rev_from <= ?6 AND w.rev_to > ?6)";
constexpr std::string_view kLayerFilter = " AND (n.layer = ?2 OR n.layer = ?3 OR n.layer = ?4)";
constexpr std::string_view kStateFilter = " AND (?5 IS NULL OR P.state = ?5)";
constexpr std::string_view kEventFilter =
    " AND EXISTS (SELECT 1 FROM events e WHERE e.node_id = n.id AND e.kind = ?7 AND "
    "e.rev <= ?6)";
constexpr std::string_view kPlaceFilter =
    " AND P.ID != ?8 AND (P.parent_id = ?9 OR ("
    "(P.min_x + P.max_x) * 0.5 BETWEEN ?10 AND ?11 AND "
    "(P.min_y + P.max_y) * 0.5 BETWEEN ?12 AND ?13 AND "
    "P.min_z BETWEEN ?14 AND ?15 AND "
    "(P.min_z + P.max_z) * 0.5 BETWEEN ?16 AND ?17 AND "
    "max(0.0, ?19 - P.max_x, P.min_x - ?22) * max(0.0, ?19 - P.max_x, P.min_x - ?22) + "
    "max(0.0, ?20 - P.max_y, P.min_y - ?23) * max(0.0, ?20 - P.max_y, P.min_y - ?23) + "
    "max(0.0, ?21 - P.max_z, P.min_z - ?24) * max(0.0, ?21 - P.max_z, P.min_z - ?24) <= ?18))";

std::string with_alias(std::string_view fragment, Access access) {
  const bool versions = access == Access::kVersionsAlive || access == Access::kVersionsByNode;
  const std::string alias = versions ? "v." : "n.";
  const std::string id = versions ? "v.node_id" : "n.id";
  std::string out;
  for (std::size_t i = 0; i < fragment.size();) {
    if (fragment.compare(i, 4, "P.ID") == 0) {
      out += id;
      i += 4;
    } else if (fragment.compare(i, 2, "P.") == 0) {
      out += alias;
      i += 2;
    } else {
      out += fragment[i++];
    }
  }
  return out;
}

Sql build_select(const NodeSelect& select) {
  Sql sql;
  const auto use = [&](std::initializer_list<Param> params) {
    sql.params.insert(sql.params.end(), params);
  };
  sql.text = with_alias(kNodeColumns, select.access);
  use({kPhraseSlot});
  switch (select.access) {
    case Access::kHead:
      if (select.place) {
        sql.text += kFromHeadPlace;
        use({kBoxX0, kBoxX1, kBoxY0, kBoxY1, kBoxZ0, kBoxZ1, kParentId});
      } else {
        sql.text += kFromHead;
      }
      break;
    case Access::kVersionsAlive:
      sql.text += Store::versions_alive_at(VersionsAccess::kAliveIndex, "?6");
      break;
    case Access::kVersionsByNode:
      sql.text += Store::versions_alive_at(VersionsAccess::kByNode, "?6");
      break;
    case Access::kAllNodes:
      sql.text += kFromAllNodes;
      break;
  }
  if (select.access != Access::kHead) use({kRevision});
  sql.text += kLayerFilter;
  use({kLayerRoom, kLayerSupport, kLayerObject});
  sql.text += with_alias(kStateFilter, select.access);
  use({kState});
  if (select.removed_only) sql.text += kRemovedFilter;
  if (select.having_event) {
    sql.text += kEventFilter;
    use({kEventKind});
  }
  if (select.place) {
    sql.text += with_alias(kPlaceFilter, select.access);
    use({kAnchorId, kParentId, kFootX0, kFootX1, kFootY0, kFootY1, kMinZ0, kMinZ1, kCentreZ0,
         kCentreZ1, kDistance2, kAnchorX0, kAnchorY0, kAnchorZ0, kAnchorX1, kAnchorY1, kAnchorZ1});
  }
  return sql;
}

LayerSet layers_for(const Phrase& phrase) {
  switch (phrase.node_class) {
    case NodeClass::kThing:
      return {false, true, true};
    case NodeClass::kObject:
      return {false, false, true};
    case NodeClass::kSurface:
      return {false, true, false};
    case NodeClass::kRoom:
      return {true, false, false};
    case NodeClass::kUnspecified:
      break;
  }
  // "what is on the table" asks for things, not rooms; a named thing may be a room too.
  return phrase.words.empty() ? LayerSet{false, true, true} : LayerSet{true, true, true};
}

NodeSelect make_select(const Phrase& phrase, Access access, Access anchor_access) {
  NodeSelect select;
  select.phrase = &phrase;
  select.layers = layers_for(phrase);
  if (phrase.state != StateFilter::kAny) select.state = to_string(phrase.state);
  select.access = access;
  if (phrase.place) {
    select.place = std::make_unique<PlaceStep>();
    select.place->relation = phrase.place->relation;
    select.place->distance = phrase.place->distance;
    select.place->anchor = make_select(phrase.place->anchor, anchor_access, anchor_access);
  }
  select.sql = build_select(select);
  return select;
}

Access versions_access(Store& store, std::int64_t revision) {
  return store.versions_access(revision) == VersionsAccess::kAliveIndex ? Access::kVersionsAlive
                                                                        : Access::kVersionsByNode;
}

class TimeResolver {
 public:
  TimeResolver(Store& store, const PlanOptions& options)
      : store_(store), options_(options), head_(store.head_revision()) {}

  std::int64_t head() const { return head_; }

  //! The revision an "at" clause means. Throws QueryError when there is none.
  std::int64_t at(const TimeRef& time) {
    switch (time.kind) {
      case TimeRef::Kind::kHead:
        return head_;
      case TimeRef::Kind::kRevision:
        if (time.number < 0 || time.number > head_ || !store_.has_revision(time.number))
          throw QueryError("revision " + std::to_string(time.number) +
                               " does not exist (revisions 0.." + std::to_string(head_) + ")",
                           time.span);
        return time.number;
      case TimeRef::Kind::kSeq: {
        const std::optional<std::int64_t> rev = store_.revision_at_seq(time.number);
        if (!rev)
          throw QueryError("no frame with seq <= " + std::to_string(time.number), time.span);
        return *rev;
      }
      case TimeRef::Kind::kStamp:
      case TimeRef::Kind::kAgo: {
        const double stamp = stamp_of(time);
        const std::optional<std::int64_t> rev = store_.revision_at_stamp(stamp);
        if (!rev)
          throw QueryError("no frame stamped at or before " + format_stamp(stamp), time.span);
        return *rev;
      }
    }
    return head_;
  }

  //! The revision a "since" clause means: before the first frame is the empty scene, 0.
  std::int64_t since(const TimeRef& time) {
    switch (time.kind) {
      case TimeRef::Kind::kSeq:
        return store_.revision_at_seq(time.number).value_or(0);
      case TimeRef::Kind::kStamp:
      case TimeRef::Kind::kAgo:
        return store_.revision_at_stamp(stamp_of(time)).value_or(0);
      default:
        return at(time);
    }
  }

 private:
  double stamp_of(const TimeRef& time) const {
    if (time.kind == TimeRef::Kind::kStamp) return time.seconds;
    const double now =
        options_.now
            ? *options_.now
            : std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch())
                  .count();
    return now - time.seconds;
  }

  Store& store_;
  const PlanOptions& options_;
  std::int64_t head_;
};

void describe_select(const NodeSelect& select, int depth, std::string& out) {
  const std::string indent(2 * static_cast<std::size_t>(depth), ' ');
  out += indent + "select " + (select.phrase->words.empty() ? "(any)" : to_string(*select.phrase)) +
         " via " + to_string(select.access) + "\n" + indent + "  " + select.sql.text + "\n";
  if (select.place) {
    out += indent + "  " + to_string(select.place->relation) + " anchors:\n";
    describe_select(select.place->anchor, depth + 2, out);
  }
}

}  // namespace

const char* to_string(Access access) {
  switch (access) {
    case Access::kHead:
      return "head (nodes, node_boxes R*Tree)";
    case Access::kVersionsAlive:
      return "node_versions_alive index";
    case Access::kVersionsByNode:
      return "node_versions primary key, per node";
    case Access::kAllNodes:
      return "nodes, removed included";
  }
  return "";
}

PlaceBounds place_bounds(Relation relation, double distance, const Box& anchor) {
  PlaceBounds b{anchor.min.x(), anchor.max.x(), anchor.min.y(), anchor.max.y(), -kInfinity,
                kInfinity,      -kInfinity,     kInfinity,      kInfinity,      anchor};
  const double top = anchor.max.z();
  switch (relation) {
    case Relation::kOn:
      b.min_z0 = top - kOnBelow;
      b.min_z1 = top + kOnAbove;
      break;
    case Relation::kIn:
      b.centre_z0 = anchor.min.z();
      b.centre_z1 = top;
      break;
    case Relation::kUnder:
      b.centre_z1 = top - kUnderMargin;
      break;
    case Relation::kAbove:
      b.min_z0 = top - kOnBelow;
      break;
    case Relation::kNear:
    case Relation::kWithin:
      b.foot_x0 = b.foot_y0 = -kInfinity;
      b.foot_x1 = b.foot_y1 = kInfinity;
      b.distance2 = distance * distance;
      break;
  }
  // The R*Tree box: every accepted candidate's box overlaps it, since a centre over the
  // footprint means the box overlaps the footprint, a bottom (or centre) height in [z0, z1]
  // means the box reaches z0 and starts below z1, and a distance at most d means the box
  // overlaps the anchor grown by d.
  const bool by_distance = relation == Relation::kNear || relation == Relation::kWithin;
  const Eigen::Vector3d grown_min = by_distance ? Eigen::Vector3d(anchor.min.array() - distance)
                                                : Eigen::Vector3d::Constant(-kInfinity);
  const Eigen::Vector3d grown_max = by_distance ? Eigen::Vector3d(anchor.max.array() + distance)
                                                : Eigen::Vector3d::Constant(kInfinity);
  const auto clamp = [](double value) {
    constexpr double kFar = 1e30;  // the R*Tree stores 32-bit floats: no infinities
    return std::clamp(value, -kFar, kFar);
  };
  b.search.min = Eigen::Vector3d(clamp(std::max(b.foot_x0, grown_min.x())),
                                 clamp(std::max(b.foot_y0, grown_min.y())),
                                 clamp(std::max({b.min_z0, b.centre_z0, grown_min.z()})));
  b.search.max = Eigen::Vector3d(clamp(std::min(b.foot_x1, grown_max.x())),
                                 clamp(std::min(b.foot_y1, grown_max.y())),
                                 clamp(std::min({b.min_z1, b.centre_z1, grown_max.z()})));
  return b;
}

Plan make_plan(const Query& query, Store& store, const PlanOptions& options) {
  TimeResolver times(store, options);
  Plan plan;
  plan.form = query.form;
  const std::optional<TimeRef>& at = query.at ? query.at : options.default_at;
  plan.revision = at ? times.at(*at) : times.head();
  if (query.form == Form::kChanges) {
    plan.since =
        query.since ? times.since(*query.since) : std::max<std::int64_t>(0, plan.revision - 1);
    if (*plan.since > plan.revision)
      throw QueryError("the start of the range (revision " + std::to_string(*plan.since) +
                           ") is after its end (revision " + std::to_string(plan.revision) + ")",
                       query.since ? query.since->span : Span{});
    return plan;
  }
  plan.access = plan.revision == times.head() && !options.force_versions
                    ? Access::kHead
                    : versions_access(store, plan.revision);
  const bool audit = query.form == Form::kHistory || query.form == Form::kWhy;
  plan.subject = make_select(query.subject, audit ? Access::kAllNodes : plan.access, plan.access);
  if (query.form == Form::kLocate && !query.subject.words.empty() && !query.subject.place &&
      query.subject.state == StateFilter::kAny) {
    plan.removed =
        std::make_unique<NodeSelect>(make_select(query.subject, Access::kAllNodes, plan.access));
    plan.removed->removed_only = true;
    plan.removed->sql = build_select(*plan.removed);
  }
  if (query.form == Form::kWhy) {
    plan.why = query.why;
    plan.unfiltered =
        std::make_unique<NodeSelect>(make_select(query.subject, Access::kAllNodes, plan.access));
    plan.subject.having_event = query.why;
    plan.subject.sql = build_select(plan.subject);
  }
  return plan;
}

std::int64_t resolve_time(const TimeRef& time, Store& store, std::optional<double> now) {
  const PlanOptions options{std::nullopt, now, false};
  return TimeResolver(store, options).at(time);
}

std::string Plan::describe() const {
  std::string out =
      "form " + std::string(to_string(form)) + ", revision " + std::to_string(revision);
  if (since) out += ", since revision " + std::to_string(*since);
  out += "\n";
  if (form != Form::kChanges) describe_select(subject, 0, out);
  if (removed) {
    out += "removed matches:\n";
    describe_select(*removed, 1, out);
  }
  return out;
}

}  // namespace lost3dsg::query
