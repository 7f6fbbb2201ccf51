#include "engine/export/planner_export.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>

#include "engine/export/scene_snapshot.h"
#include "engine/export/tokens.h"

namespace lost3dsg {

namespace {

using nlohmann::json;

//! Words of a description the planner sees: enough to tell look-alikes apart (the simulator's
//! and the paper's descriptions have 6 to 12), bounded so that one long text cannot eat the
//! budget of a room.
constexpr std::size_t kDescriptionWords = 12;

//! What each object row holds, in order (docs/planning.md).
const json& object_columns() {
  static const json columns = {"id",        "label",   "color", "material",   "description",
                               "centre_cm", "size_cm", "state", "seen_s_ago", "seen_seq"};
  return columns;
}

json optional_text(const std::optional<std::string>& text) {
  return text ? json(*text) : json(nullptr);
}

//! The words of a text, lower-cased, for comparing.
std::set<std::string> words_of(const std::optional<std::string>& text) {
  std::set<std::string> words;
  std::istringstream in(text.value_or(""));
  for (std::string word; in >> word;) {
    std::transform(word.begin(), word.end(), word.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    words.insert(word);
  }
  return words;
}

//! The description without what the row says already: its leading articles and words of the
//! label, colour and material ("a red ceramic mug with a chipped rim" -> "with a chipped rim"),
//! then at most kDescriptionWords words. The whole description when nothing would be left.
std::string short_description(const Node& node) {
  std::set<std::string> known = words_of(node.label);
  known.merge(words_of(node.color));
  known.merge(words_of(node.material));
  known.insert({"a", "an", "the"});
  std::istringstream in(*node.description);
  std::vector<std::string> words;
  for (std::string word; in >> word;) words.push_back(word);
  std::size_t start = 0;
  while (start < words.size() && known.count(*words_of(words[start]).begin())) ++start;
  if (start == words.size()) start = 0;
  std::string out;
  for (std::size_t n = start; n < words.size() && n < start + kDescriptionWords; ++n)
    out += (out.empty() ? "" : " ") + words[n];
  return out;
}

std::array<std::int64_t, 3> centimetres(const Eigen::Vector3d& metres) {
  return {std::llround(metres.x() * 100), std::llround(metres.y() * 100),
          std::llround(metres.z() * 100)};
}
std::array<std::int64_t, 3> centre_cm(const Box& box) {
  return centimetres((box.min + box.max) / 2);
}
std::array<std::int64_t, 3> size_cm(const Box& box) { return centimetres(box.max - box.min); }

//! A node as a row of object_columns().
json object_row(const SnapshotNode& entry, std::optional<double> now) {
  const Node& node = entry.node;
  json seen_ago = nullptr, seen_seq = nullptr;
  if (entry.last_seen) {
    seen_seq = entry.last_seen->seq;
    if (now) seen_ago = std::llround(*now - entry.last_seen->stamp);
  }
  return json::array({node.id, node.label, optional_text(node.color), optional_text(node.material),
                      node.description ? json(short_description(node)) : json(),
                      centre_cm(node.box), size_cm(node.box), to_string(node.state), seen_ago,
                      seen_seq});
}

//! How much of a room the export shows, least to most. A folded room is a row of "folded"
//! (folded_columns()), not an entry of "rooms".
enum class View { kFolded, kCounts, kFocus, kFull };
constexpr std::size_t kViews = 4;

const char* view_name(View view) {
  static constexpr const char* kNames[] = {"folded", "counts", "focus", "full"};
  return kNames[static_cast<std::size_t>(view)];
}

//! What each row of "folded" holds, in order (docs/planning.md).
const json& folded_columns() {
  static const json columns = {"id", "name", "objects", "surfaces"};
  return columns;
}

//! What the export shows and keeps expanded, beyond the scene itself.
struct Context {
  std::optional<double> now;
  std::set<std::int64_t> focus;                   //!< focused nodes alive at the revision
  std::set<std::int64_t> focus_surfaces;          //!< focused surfaces and those of focused objects
  const std::set<std::int64_t>* shown = nullptr;  //!< --since: the changed nodes; null: all

  bool shows(const SnapshotNode* node) const {
    return shown == nullptr || shown->count(node->node.id) > 0;
  }
  bool shows(const SurfaceView& surface) const {
    return shows(surface.surface) ||
           std::any_of(surface.objects.begin(), surface.objects.end(),
                       [&](const SnapshotNode* object) { return shows(object); });
  }
  bool shows(const RoomView& room) const {
    return shows(room.room) ||
           std::any_of(room.surfaces.begin(), room.surfaces.end(),
                       [&](const SurfaceView& surface) { return shows(surface); }) ||
           std::any_of(room.objects.begin(), room.objects.end(),
                       [&](const SnapshotNode* object) { return shows(object); });
  }
};

json surface_entry(const SurfaceView& surface, const Context& context) {
  const Node& node = surface.surface->node;
  json entry = {{"id", node.id},
                {"label", node.label},
                {"centre_cm", centre_cm(node.box)},
                {"size_cm", size_cm(node.box)},
                {"state", to_string(node.state)}};
  if (node.name && *node.name != node.label) entry["name"] = *node.name;  // else it says nothing
  json objects = json::array();
  for (const SnapshotNode* object : surface.objects)
    if (context.shows(object)) objects.push_back(object_row(*object, context.now));
  entry["objects"] = std::move(objects);
  return entry;
}

void count_label(json& counts, const std::string& label) {
  counts[label] = counts.value(label, 0) + 1;
}

//! The room as shown at `view`: full lists, the focused surfaces and objects with counts per
//! label of the rest, counts only, or a row of folded_columns() with totals only.
json room_entry(const RoomView& room, View view, const Context& context) {
  json surfaces = json::array(), objects = json::array();
  json surface_counts = json::object(), object_counts = json::object();
  std::int64_t surface_total = 0, object_total = 0;
  for (const SurfaceView& surface : room.surfaces) {
    if (!context.shows(surface)) continue;
    if (view == View::kFull ||
        (view == View::kFocus && context.focus_surfaces.count(surface.surface->node.id) > 0)) {
      surfaces.push_back(surface_entry(surface, context));
      continue;
    }
    ++surface_total;
    count_label(surface_counts, surface.surface->node.label);
    for (const SnapshotNode* object : surface.objects) {
      if (!context.shows(object)) continue;
      ++object_total;
      count_label(object_counts, object->node.label);
    }
  }
  for (const SnapshotNode* object : room.objects) {
    if (!context.shows(object)) continue;
    if (view == View::kFull || (view == View::kFocus && context.focus.count(object->node.id))) {
      objects.push_back(object_row(*object, context.now));
    } else {
      ++object_total;
      count_label(object_counts, object->node.label);
    }
  }
  if (view == View::kFolded)
    return json::array({room.room->node.id, room.room->display(), object_total, surface_total});
  json entry = {
      {"id", room.room->node.id}, {"name", room.room->display()}, {"view", view_name(view)}};
  if (view != View::kCounts) {
    entry["objects"] = std::move(objects);
    entry["surfaces"] = std::move(surfaces);
  }
  if (view != View::kFull) {
    entry["counts"] = {{"objects", std::move(object_counts)},
                       {"surfaces", std::move(surface_counts)}};
  }
  return entry;
}

//! A room of the export: how much of it must be shown, how much is, and what each view costs.
struct RoomPlan {
  const RoomView* room = nullptr;
  View floor = View::kFolded;  //!< the least it may show (focus, --expand)
  View view = View::kFull;
  double relevance = 0;  //!< the stamp of its latest sighting; the lowest collapses first
  std::array<std::optional<json>, kViews> entries;
  std::array<std::size_t, kViews> tokens{};

  std::size_t cost(View at, const Context& context) {
    std::optional<json>& entry = entries[static_cast<std::size_t>(at)];
    if (!entry) {
      entry = room_entry(*room, at, context);
      tokens[static_cast<std::size_t>(at)] = estimate_tokens(entry->dump());
    }
    return tokens[static_cast<std::size_t>(at)];
  }
};

double latest_sighting(const RoomView& room) {
  double latest = -std::numeric_limits<double>::infinity();
  auto see = [&](const SnapshotNode* node) {
    if (node->last_seen) latest = std::max(latest, node->last_seen->stamp);
  };
  see(room.room);
  for (const SurfaceView& surface : room.surfaces) {
    see(surface.surface);
    for (const SnapshotNode* object : surface.objects) see(object);
  }
  for (const SnapshotNode* object : room.objects) see(object);
  return latest;
}

//! The focused nodes alive in the snapshot, and the surfaces that hold them.
void resolve_focus(const Snapshot& snapshot, const std::vector<std::int64_t>& focus,
                   Context& context) {
  for (std::int64_t id : focus) {
    auto it = snapshot.nodes.find(id);
    if (it == snapshot.nodes.end()) continue;
    context.focus.insert(id);
    const Node& node = it->second.node;
    if (node.layer == Layer::kSupport) context.focus_surfaces.insert(id);
    if (node.layer == Layer::kObject && node.parent_id)
      context.focus_surfaces.insert(*node.parent_id);
  }
}

View floor_of(const RoomView& room, const Context& context, const std::set<std::int64_t>& expand) {
  const std::int64_t id = room.room->node.id;
  if (expand.count(id) || context.focus.count(id)) return View::kFull;
  auto focused = [&](const SnapshotNode* node) { return context.focus.count(node->node.id) > 0; };
  for (const SurfaceView& surface : room.surfaces)
    if (focused(surface.surface) ||
        std::any_of(surface.objects.begin(), surface.objects.end(), focused))
      return View::kFocus;
  return std::any_of(room.objects.begin(), room.objects.end(), focused) ? View::kFocus
                                                                        : View::kFolded;
}

//! What the number `value` adds to estimate_tokens(): one per started three digits.
std::size_t number_tokens(std::size_t value) { return (std::to_string(value).size() + 2) / 3; }

//! The "folded" member with no rows: what folding the first room adds besides its row.
json empty_folded() { return {{"columns", folded_columns()}, {"rooms", json::array()}}; }

//! Lowers the views of the least relevant rooms (none of which starts folded), first to counts,
//! then to folded, until the export's estimate (`base`: everything but the rooms) fits
//! `budget`; ExportError if it cannot. The commas are counted as if every room were in one
//! list, which is at least as many as "rooms" and "folded" hold between them.
void fit_budget(std::vector<RoomPlan>& plans, std::size_t base, std::size_t budget,
                const Context& context) {
  std::size_t total = base + (plans.empty() ? 0 : plans.size() - 1);
  for (RoomPlan& plan : plans) total += plan.cost(plan.view, context);
  // ',"folded":' and the member's frame, added with the first folded room.
  const std::size_t folded_frame = estimate_tokens(",\"folded\":" + empty_folded().dump());
  bool folded = false;
  std::vector<RoomPlan*> order;
  order.reserve(plans.size());
  for (RoomPlan& plan : plans) order.push_back(&plan);
  std::stable_sort(order.begin(), order.end(), [](const RoomPlan* a, const RoomPlan* b) {
    return a->relevance < b->relevance;
  });
  for (View target : {View::kCounts, View::kFolded}) {
    for (RoomPlan* plan : order) {
      if (total <= budget) return;
      const View lowered = std::max(target, plan->floor);
      if (lowered >= plan->view) continue;
      total -= plan->cost(plan->view, context);
      plan->view = lowered;
      total += plan->cost(lowered, context);
      if (lowered == View::kFolded && !folded) total += folded_frame, folded = true;
    }
  }
  if (total > budget) {
    throw ExportError("--max-tokens " + std::to_string(budget) +
                      " is too small: with every room collapsed as far as the focus and "
                      "--expand allow, the export still takes about " +
                      std::to_string(total) + " tokens");
  }
}

//! What differs between two scenes, as the "since" member; `shown` gets every node alive now
//! that was added, moved or changed.
json since_entry(const Snapshot& then, const Snapshot& now, const Context& context,
                 std::set<std::int64_t>& shown) {
  const SceneChanges changes = changes_between(then, now);
  for (const auto* ids : {&changes.added, &changes.moved, &changes.changed})
    shown.insert(ids->begin(), ids->end());
  json removed = json::array();
  for (std::int64_t id : changes.removed)
    removed.push_back(object_row(then.nodes.at(id), context.now));
  return {{"revision", then.revision},
          {"added", changes.added},
          {"moved", changes.moved},
          {"changed", changes.changed},
          {"removed", std::move(removed)}};
}

json unplaced_entry(const Snapshot& snapshot, const Context& context) {
  json surfaces = json::array(), objects = json::array();
  for (const SurfaceView& surface : snapshot.loose_surfaces)
    if (context.shows(surface)) surfaces.push_back(surface_entry(surface, context));
  for (const SnapshotNode* object : snapshot.unplaced)
    if (context.shows(object)) objects.push_back(object_row(*object, context.now));
  return {{"objects", std::move(objects)}, {"surfaces", std::move(surfaces)}};
}

//! Everything but the rooms' entries: the rooms list is left empty.
json frame_of_export(const Snapshot& snapshot, const PlannerOptions& options,
                     const Context& context) {
  json doc = {{"format", "lost3dsg.planner/1"},
              {"revision", snapshot.revision},
              {"columns", object_columns()},
              {"now", context.now ? json(*context.now) : json()},
              {"seq", snapshot.frame ? json(snapshot.frame->seq) : json()},
              {"stamp", snapshot.frame ? json(snapshot.frame->stamp) : json()},
              {"rooms", json::array()},
              {"unplaced", unplaced_entry(snapshot, context)},
              {"tokens", 0}};
  if (options.focus_phrase) {
    doc["focus"] = {{"phrase", *options.focus_phrase}, {"ids", context.focus}};
  }
  // The budget's own figures at their widest: the final count has no more digits than it.
  if (options.max_tokens) doc["max_tokens"] = doc["tokens"] = *options.max_tokens;
  return doc;
}

//! Sets "tokens" to the estimate of the compact text of `doc`, its own digits included.
void count_tokens(json& doc) {
  doc["tokens"] = 0;
  const std::size_t without = estimate_tokens(doc.dump()) - 1;  // the "0"
  std::size_t tokens = without + 1;
  while (without + number_tokens(tokens) != tokens) tokens = without + number_tokens(tokens);
  doc["tokens"] = tokens;
}

}  // namespace

json export_planner(Store& store, const PlannerOptions& options) {
  const ReadTransaction transaction = store.read_snapshot();  // both scenes from one commit
  const Snapshot snapshot = snapshot_at(store, options.revision);
  Context context;
  context.now = options.now      ? options.now
                : snapshot.frame ? std::optional<double>(snapshot.frame->stamp)
                                 : std::nullopt;
  resolve_focus(snapshot, options.focus, context);
  const std::set<std::int64_t> expand = rooms_named(snapshot, options.expand);
  std::set<std::int64_t> shown;
  json since;
  if (options.since) {
    if (!store.has_revision(*options.since) || *options.since > options.revision) {
      throw ExportError("--since: no revision " + std::to_string(*options.since) +
                        " at or before revision " + std::to_string(options.revision));
    }
    since = since_entry(snapshot_at(store, *options.since), snapshot, context, shown);
    context.shown = &shown;
  }
  json doc = frame_of_export(snapshot, options, context);
  if (options.since) doc["since"] = std::move(since);

  std::vector<RoomPlan> plans;
  for (const RoomView& room : snapshot.rooms) {
    if (!context.shows(room)) continue;
    RoomPlan plan;
    plan.room = &room;
    plan.floor = floor_of(room, context, expand);
    plan.view = options.collapse ? std::max(View::kCounts, plan.floor) : View::kFull;
    plan.relevance = latest_sighting(room);
    plans.push_back(std::move(plan));
  }
  if (options.max_tokens) {
    fit_budget(plans, estimate_tokens(doc.dump()), static_cast<std::size_t>(*options.max_tokens),
               context);
  }
  json& rooms = doc["rooms"];
  json folded = empty_folded();
  for (RoomPlan& plan : plans) {
    plan.cost(plan.view, context);
    json& entry = *plan.entries[static_cast<std::size_t>(plan.view)];
    (plan.view == View::kFolded ? folded["rooms"] : rooms).push_back(std::move(entry));
  }
  if (!folded["rooms"].empty()) doc["folded"] = std::move(folded);
  count_tokens(doc);
  return doc;
}

}  // namespace lost3dsg
