#include "engine/tracking/reidentification.h"

#include <algorithm>

#include "engine/tracking/reasons.h"

namespace lost3dsg {

std::optional<std::size_t> Reidentification::seen(RevisionWriter& writer, std::size_t n,
                                                  bool first_description, std::int64_t rev) {
  const Tracked& tracked = tracker_.nodes()[n];
  const bool young = rev - tracked.first_seen_rev <= config_.reidentify.within;
  if (!(first_description || young) || !config_.reidentify.enabled) return std::nullopt;
  const auto within = first_description ? std::nullopt : std::optional(config_.reidentify.within);
  if (const auto old = same_object(n, true, within)) {
    const std::int64_t revisions_after =
        tracked.first_seen_rev - tracker_.nodes()[old->node].last_seen_rev;
    merge_moved(writer, old->node, n,
                reasons::removed_then_seen(tracked.node.id, first_description, revisions_after,
                                           old->components));
    return old->node;
  }
  return std::nullopt;
}

void Reidentification::gone(RevisionWriter& writer, std::size_t n, std::string why,
                            const nlohmann::json& details) {
  std::vector<Tracked>& nodes = tracker_.nodes();
  const Tracked& t = nodes[n];
  // The node it may have become: the far node linked to it, or one like it first seen since.
  std::optional<std::size_t> found;
  auto twin = std::find_if(nodes.begin(), nodes.end(), [&](const Tracked& other) {
    return t.moved_to && other.node.id == *t.moved_to && Tracker::live(other);
  });
  if (twin != nodes.end()) {
    found = static_cast<std::size_t>(twin - nodes.begin());
  } else if (const auto alike =
                 config_.reidentify.enabled ? same_object(n, false, std::nullopt) : std::nullopt) {
    found = alike->node;
    why += reasons::like_first_seen_since(alike->components);
  }
  if (found) {
    merge_moved(writer, n, *found, why);
  } else {
    tracker_.remove(writer, n, why, details);
  }
}

// An object seen at two places is one node, not two, when the evidence allows it: the one node
// (removed or live, as asked) described alike (reidentify_description, LSF >= tau_recover),
// never seen together with nodes[index], with none as close behind it (move_ambiguity_margin). A
// node described for the first time asks among the removed (an object moved while unobserved, first
// seen again by a failed VLM call, which cannot claim a move); so does a node in its first
// reidentify_within frames, among the nodes last seen at most that long before it (an object
// moved in sight, its old place seen empty before its new one, first seen there by a detection
// too noisy to bring its node back); a node being removed asks among the live (its object seen
// elsewhere by a detection too noisy to claim a move: its place now tells).
std::optional<Reidentification::SameObject> Reidentification::same_object(
    std::size_t index, bool among_removed, std::optional<std::int64_t> within) {
  std::vector<Tracked>& nodes = tracker_.nodes();
  Tracked& self = nodes[index];
  const LsfAttributes& attributes = self.lsf_view();
  std::optional<SameObject> best;
  double second_total = 0;
  for (std::size_t n : tracker_.far_candidates(self.node.layer, attributes)) {
    Tracked& t = nodes[n];
    if (n == index || Tracker::live(t) == among_removed || t.moved_to || t.node.name) continue;
    // Never seen together: the older's last sighting before the newer's first, in revisions.
    const Tracked& older = among_removed ? t : self;
    const Tracked& newer = among_removed ? self : t;
    if (!older.last_seen_rev || !newer.first_seen_rev ||
        older.last_seen_rev >= newer.first_seen_rev ||
        (within && newer.first_seen_rev - older.last_seen_rev > *within)) {
      continue;
    }
    const LsfComponents c = lsf(attributes, t.lsf_view(), tracker_.options());
    const std::optional<double> described = c[LsfPart::description].similarity;
    if (!c.total || *c.total < config_.match.tau_recover || !described ||
        *described < config_.reidentify.description)
      continue;
    if (!best || *c.total > *best->components.total) {
      if (best) second_total = *best->components.total;
      best = SameObject{n, c};
    } else {
      second_total = std::max(second_total, *c.total);
    }
  }
  if (!best || *best->components.total - second_total < config_.match.move_ambiguity_margin) {
    return std::nullopt;
  }
  return best;
}

// One object that moved: the old node takes the found node's place and keeps its id; the found
// node goes, merged into it.
void Reidentification::merge_moved(RevisionWriter& writer, std::size_t index, std::size_t found,
                                   const std::string& why) {
  Tracked& old = tracker_.nodes()[index];
  const Tracked& twin = tracker_.nodes()[found];
  const Box from = old.node.box;
  old.node.box = twin.node.box;
  old.box_mean = twin.box_mean;
  old.box_samples = twin.box_samples;
  old.node.state = NodeState::kPersistent;
  old.node.last_seen_seq = twin.node.last_seen_seq;
  old.last_seen_rev = twin.last_seen_rev;
  writer.set_sightings(old.node.id, old.first_seen_rev, old.last_seen_rev, old.box_mean,
                       old.box_samples);
  old.node.observations += twin.node.observations;
  if (!twin.description.empty() && old.description.size() == twin.description.size()) {
    const auto n = static_cast<float>(old.description_count),
               m = static_cast<float>(twin.description_count);
    for (std::size_t i = 0; i < old.description.size(); ++i) {
      old.description[i] = (old.description[i] * n + twin.description[i] * m) / (n + m);
    }
    l2_normalise(old.description);
    old.description_count += twin.description_count;
    if (tracker_.encoder()) {
      writer.set_embedding(old.node.id, tracker_.encoder()->model_id(), old.description_count,
                           old.description);
    }
  }
  tracker_.clear_misses(writer, old);
  tracker_.link_move(writer, old, std::nullopt);
  tracker_.reparent(old);
  tracker_.file(index);
  writer.update(old.node, {EventKind::kMove,
                           reasons::same_object_moved(
                               why, twin.node.id, (twin.node.box.center() - from.center()).norm()),
                           std::nullopt,
                           {{"from", box_json(from)}, {"merged", twin.node.id}}});
  tracker_.remove(writer, found, reasons::merged_into(old.node.id), {{"merged_into", old.node.id}});
  // Merged: it never comes back on its own.
  tracker_.link_move(writer, tracker_.nodes()[found], old.node.id);
}

}  // namespace lost3dsg
