// Ours: candidates at the node's place (spatially gated) or, for a clear semantic match, far
// from it (a move); one-to-one by maximal total utility, at the nodes' places first, then far.
#include <algorithm>
#include <map>
#include <set>

#include "engine/tracking/assignment.h"
#include "engine/tracking/association.h"

namespace lost3dsg {

namespace {

// A node whose place was seen without it (removed, or uncertain: its place is doubtful) is the
// better explanation of a far sighting of its look: a look-alike believed at its place would
// have to have moved unobserved.
bool seen_gone(const Tracked& t) { return t.node.state != NodeState::kPersistent; }

struct Candidate {
  std::size_t node;
  LsfComponents components;
  double distance;
  double closeness;  // 1 at the node's centre, 0 at the gate
  bool near;
  bool place_only = false;  // admitted on the place alone, not on the LSF
};

// One frame's association: the candidates of each detection, and the pairs made so far.
class FrameAssociation {
 public:
  FrameAssociation(Tracker& tracker, const MatchConfig& match, const OursAssociation& rule,
                   const std::vector<Encoded>& detections, Mode mode)
      : tracker_(tracker),
        nodes_(tracker.nodes()),
        match_(match),
        rule_(rule),
        detections_(detections),
        far_too_(mode == Mode::kTracking || rule.moves_in_exploration),
        candidates_(detections.size()),
        decisions_(detections.size()),
        maybe_moved_(detections.size()),
        best_total_(detections.size()),
        considered_(detections.size()),
        paired_(detections.size()),
        taken_(nodes_.size(), false),
        yielded_(detections.size()) {}

  std::vector<Decision> associate();

 private:
  // Weighs node n as a candidate of detection d (once per pair).
  void consider(std::size_t d, std::size_t n);
  void add(std::size_t d, const Candidate& candidate);
  // One to one by maximal total utility, over the candidates (only those at the nodes' places
  // with `near_only`), between the detections not yet paired and the nodes not yet taken.
  void pair_up(bool near_only);
  // Undoes d's pair at a node's place when it is weak and disagrees on what the object is.
  void yield_if_weak(std::size_t d);
  const Candidate& candidate_of(std::size_t d, std::size_t n) const;
  // Detection d's decision from its pair, or, unpaired, a spawn or a drop.
  void decide(std::size_t d);

  Tracker& tracker_;
  std::vector<Tracked>& nodes_;
  const MatchConfig& match_;
  const OursAssociation& rule_;
  const std::vector<Encoded>& detections_;
  const bool far_too_;  // far matches (moves) count in this frame
  std::vector<std::vector<Candidate>> candidates_;
  std::vector<Decision> decisions_;
  // Per detection, the far live node most like it (LSF >= tau_move) even when it cannot claim a
  // move: if the detection spawns, that node may be it, moved.
  std::vector<std::optional<Candidate>> maybe_moved_;
  std::map<std::size_t, std::size_t> column_of_;  // node index -> column
  std::vector<std::size_t> columns_;
  std::vector<std::optional<double>> best_total_;   // per detection, its best LSF (best_other's)
  std::vector<std::set<std::size_t>> considered_;   // per detection, the nodes weighed
  std::vector<std::optional<std::size_t>> paired_;  // node index
  std::vector<bool> taken_;
  // Per detection, the node of a near pair that was undone (weak_near_yields): in the second
  // round it counts as far, with a lead of move_ambiguity_margin.
  std::vector<std::optional<std::size_t>> yielded_;
};

std::vector<Decision> FrameAssociation::associate() {
  // A detection is paired at its place when it can be; only the detections left over look far
  // (a move): in a tracking frame that is few of them, and the far search reads every
  // description embedding of the layer.
  for (std::size_t d = 0; d < detections_.size(); ++d) {
    for (std::size_t n : tracker_.near_candidates(detections_[d])) consider(d, n);
  }
  pair_up(true);
  if (far_too_) {
    for (std::size_t d = 0; d < detections_.size(); ++d) {
      if (rule_.weak_near_yields && paired_[d]) yield_if_weak(d);
      if (paired_[d]) continue;
      for (std::size_t n :
           tracker_.far_candidates(detections_[d].layer, detections_[d].attributes)) {
        consider(d, n);
      }
    }
    pair_up(false);
  }
  for (std::size_t d = 0; d < detections_.size(); ++d) decide(d);
  return std::move(decisions_);
}

void FrameAssociation::consider(std::size_t d, std::size_t n) {
  if (!considered_[d].insert(n).second) return;
  const Encoded& e = detections_[d];
  Tracked& t = nodes_[n];
  if (!Tracker::live(t) && t.moved_to) return;
  LsfComponents c = lsf(e.attributes, t.lsf_view(), tracker_.options());
  const double distance = (t.node.box.center() - e.detection.box.center()).norm();
  const double gate = tracker_.near_gate(box_diagonal(t.node.box), box_diagonal(e.detection.box));
  const bool near = distance <= gate;
  // No semantic evidence, or only labels on the node's box (a failed VLM call: a detector's
  // labels of one object vary, "tea cup" for a mug, and word vectors rank them no better): the
  // place alone may match a persistent node; it never moves or brings back a node.
  const bool only_labels = !c[LsfPart::colour].similarity && !c[LsfPart::material].similarity &&
                           !c[LsfPart::description].similarity;
  const bool persistent = t.node.state == NodeState::kPersistent;
  const bool on_its_box = persistent && only_labels && rule_.label_only_place_iou > 0 &&
                          iou(t.node.box, e.detection.box) >= rule_.label_only_place_iou;
  if (!c.total || on_its_box) {
    const bool place_only = !c.total || *c.total < match_.tau_near;
    if (near && persistent) {
      add(d, {n, c, distance, std::max(0.0, 1.0 - distance / gate), true, place_only});
    }
    return;
  }
  if (!best_total_[d] || *c.total > *best_total_[d]) {
    best_total_[d] = c.total;
    decisions_[d].best_other = t.node.id;
    decisions_[d].components = c;
    decisions_[d].distance = distance;
  }
  // The map's fixed surfaces match only at their place. A removed node may come back far
  // from it: the object was moved while unobserved and its old place was seen empty.
  // Exploration assumes a static world (the paper's premise): nothing moves while mapping.
  const bool may_move = !t.node.name && (Tracker::live(t) || rule_.recover_removed) && far_too_;
  const double tau = t.node.state == NodeState::kPersistent ? match_.tau_near : match_.tau_recover;
  // A far match claims a move: the description, which tells look-alikes apart, must agree.
  const std::optional<double> described = c[LsfPart::description].similarity;
  // What it is and how it is described both disagree: another object at its place.
  const std::optional<double> named = c[LsfPart::label].similarity;
  const bool unlike = named && described && *named < rule_.near_min_agreement &&
                      *described < rule_.near_min_agreement;
  const bool admissible = near ? *c.total >= tau && !unlike
                               : may_move && *c.total >= rule_.tau_move && described &&
                                     *described >= match_.tau_move_description;
  const Candidate candidate{n, c, distance, std::max(0.0, 1.0 - distance / gate), near};
  if (admissible) add(d, candidate);
  if (!near && may_move && Tracker::live(t) && *c.total >= rule_.tau_move &&
      (!described || *described >= match_.tau_move_description) &&
      (!maybe_moved_[d] || *c.total > *maybe_moved_[d]->components.total)) {
    maybe_moved_[d] = candidate;
  }
}

void FrameAssociation::add(std::size_t d, const Candidate& candidate) {
  if (!column_of_.count(candidate.node)) {
    column_of_[candidate.node] = columns_.size();
    columns_.push_back(candidate.node);
  }
  candidates_[d].push_back(candidate);
}

void FrameAssociation::pair_up(bool near_only) {
  std::vector<std::vector<std::optional<double>>> utility(
      detections_.size(), std::vector<std::optional<double>>(columns_.size()));
  for (std::size_t d = 0; d < detections_.size(); ++d) {
    if (paired_[d]) continue;
    for (const Candidate& c : candidates_[d]) {
      if ((near_only && !c.near) || taken_[c.node]) continue;
      const double semantic = c.components.total.value_or(0.0);
      const double far_lead = seen_gone(nodes_[c.node]) ? match_.move_ambiguity_margin : 0.0;
      utility[d][column_of_[c.node]] =
          c.node == yielded_[d] ? semantic + match_.move_ambiguity_margin
          : c.near              ? 1.0 + semantic + rule_.spatial_weight * c.closeness
                                : semantic + far_lead;
    }
  }
  const std::vector<std::optional<std::size_t>> assigned = assign_one_to_one(utility);
  for (std::size_t d = 0; d < detections_.size(); ++d) {
    if (!assigned[d]) continue;
    paired_[d] = columns_[*assigned[d]];
    taken_[*paired_[d]] = true;
  }
}

void FrameAssociation::yield_if_weak(std::size_t d) {
  // Paired at a node's place, but weakly and disagreeing on what the object is: a node
  // elsewhere may be it (an object put where another one was, not yet seen gone).
  const LsfComponents& c = candidate_of(d, *paired_[d]).components;
  const std::optional<double> named = c[LsfPart::label].similarity;
  if (c.total && *c.total < rule_.tau_move && named && *named < rule_.near_min_agreement) {
    yielded_[d] = paired_[d];
    taken_[*paired_[d]] = false;
    paired_[d].reset();
  }
}

const Candidate& FrameAssociation::candidate_of(std::size_t d, std::size_t n) const {
  return *std::find_if(candidates_[d].begin(), candidates_[d].end(),
                       [&](const Candidate& c) { return c.node == n; });
}

void FrameAssociation::decide(std::size_t d) {
  Decision& decision = decisions_[d];
  if (!paired_[d]) {
    const auto& confidence = detections_[d].detection.confidence;
    decision.kind = confidence && *confidence < rule_.spawn_min_confidence ? Decision::Kind::kDrop
                                                                           : Decision::Kind::kSpawn;
    if (maybe_moved_[d] && !taken_[maybe_moved_[d]->node]) decision.link = maybe_moved_[d]->node;
    return;
  }
  const std::size_t n = *paired_[d];
  const Candidate& chosen = candidate_of(d, n);
  decision.node = n;
  decision.components = chosen.components;
  decision.distance = chosen.distance;
  decision.best_other.reset();
  decision.far = !chosen.near;
  decision.place_only = chosen.place_only;
  const bool was_lost = nodes_[n].node.state != NodeState::kPersistent;
  if (chosen.near) {
    decision.kind = was_lost ? Decision::Kind::kRecover : Decision::Kind::kUpdate;
    return;
  }
  // A far match moves the node only when no other free node of the same standing (seen gone
  // or believed in place) is about as similar: with a look-alike around, the detection is a
  // new node and the matched node's place is doubtful.
  const double bar =
      std::max(rule_.tau_move, *chosen.components.total - match_.move_ambiguity_margin);
  for (const Candidate& other : candidates_[d]) {
    const bool outranked = seen_gone(nodes_[n]) && !seen_gone(nodes_[other.node]);
    if (other.node != n && !taken_[other.node] && !outranked &&
        other.components.total.value_or(0.0) >= bar) {
      decision.ambiguous_move = true;
      decision.best_other = nodes_[other.node].node.id;
    }
  }
  decision.kind = decision.ambiguous_move    ? Decision::Kind::kSpawn
                  : Tracker::live(nodes_[n]) ? Decision::Kind::kMove
                                             : Decision::Kind::kRecover;
  if (decision.ambiguous_move && Tracker::live(nodes_[n])) decision.link = n;
}

}  // namespace

Associator ours_association(Tracker& tracker, const MatchConfig& match,
                            const OursAssociation& rule) {
  return [&tracker, &match, &rule](const std::vector<Encoded>& detections, Mode mode) {
    return FrameAssociation(tracker, match, rule, detections, mode).associate();
  };
}

}  // namespace lost3dsg
