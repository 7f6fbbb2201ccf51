#include "engine/tracking/apply_decisions.h"

#include <optional>
#include <string>

#include "engine/tracking/reasons.h"

namespace lost3dsg {

namespace {

class DecisionApplier {
 public:
  DecisionApplier(Tracker& tracker, Reidentification& reidentification, const UpdateConfig& config,
                  const FrameRevision& revision)
      : tracker_(tracker),
        reidentification_(reidentification),
        config_(config),
        frame_(revision.frame),
        writer_(revision.writer),
        mode_(revision.mode),
        rev_(revision.writer.revision()),
        seen_(tracker.nodes().size(), false) {}

  void apply(int index, const Encoded& e, const Decision& decision);
  std::vector<bool> seen() && { return std::move(seen_); }

 private:
  void spawn(int index, const Encoded& e, const Decision& decision);
  //! Why the detection spawns: what the association found instead of a match. A replacement
  //! removes the paper's matched node, or makes it uncertain; a look-alike far away is made
  //! uncertain.
  std::string spawn_reason(const Encoded& e, const Decision& decision);
  std::string replace(const Encoded& e, const Decision& decision);
  std::string doubt_look_alike(const Encoded& e, const Decision& decision);
  void sight(int index, const Encoded& e, const Decision& decision);
  //! The event of a sighting that changed the node (`before`: the node before it).
  EventRecord sighting_event(const Encoded& e, const Decision& decision, const Node& before,
                             std::int64_t observation) const;

  Tracker& tracker_;
  Reidentification& reidentification_;
  const UpdateConfig& config_;
  const Frame& frame_;
  RevisionWriter& writer_;
  const Mode mode_;
  const std::int64_t rev_;
  std::vector<bool> seen_;
};

void DecisionApplier::apply(int index, const Encoded& e, const Decision& decision) {
  switch (decision.kind) {
    case Decision::Kind::kDrop:
      writer_.add_observation(index, e.detection, std::nullopt, "dropped",
                              match_score(decision.components));
      break;
    case Decision::Kind::kReplace:
    case Decision::Kind::kSpawn:
      spawn(index, e, decision);
      break;
    case Decision::Kind::kUpdate:
    case Decision::Kind::kMove:
    case Decision::Kind::kRecover:
      sight(index, e, decision);
      break;
  }
}

void DecisionApplier::spawn(int index, const Encoded& e, const Decision& decision) {
  const MatchScore score = match_score(decision.components);
  // A spawn first takes the pending detection it confirms; a doubtful one with nothing to
  // confirm waits for its own confirmation.
  std::optional<Pending> confirmed;
  if (decision.kind == Decision::Kind::kSpawn) {
    confirmed = tracker_.take_confirmed(e);
    if (confirmed) {
      confirmed->encoded.bind();
    } else if (tracker_.needs_confirmation(e.detection)) {
      const std::int64_t observation =
          writer_.add_observation(index, e.detection, std::nullopt, "pending", score);
      tracker_.wait_for_confirmation({e, observation, rev_, frame_.seq});
      return;
    }
  }
  std::string reason = spawn_reason(e, decision);
  if (confirmed) {
    reason = reasons::confirms(confirmed->seq, confirmed->encoded.detection.confidence, reason);
  }
  if (decision.link) reason += reasons::may_be_it_moved(tracker_.nodes()[*decision.link].node.id);
  const std::int64_t observation =
      writer_.add_observation(index, e.detection, std::nullopt, "spawn", score);
  Tracked tracked;
  tracked.node.layer = e.layer;
  if (confirmed) {
    tracker_.observe(tracked, confirmed->encoded, confirmed->seq, confirmed->rev, nullptr);
  }
  tracker_.observe(tracked, e, frame_.seq, rev_, nullptr);
  tracker_.reparent(tracked);
  writer_.spawn(tracked.node, {EventKind::kSpawn, reason, observation,
                               decision_figures(decision, e.detection.box)});
  writer_.resolve_observation(observation, tracked.node.id, "spawn");
  if (confirmed) {
    writer_.resolve_observation(confirmed->observation, tracked.node.id, "spawn");
    tracker_.write_aggregates(writer_, tracked, confirmed->encoded, nullptr);
  }
  tracker_.write_aggregates(writer_, tracked, e, nullptr);
  if (decision.link) tracker_.link_move(writer_, tracker_.nodes()[*decision.link], tracked.node.id);
  tracker_.add(std::move(tracked));
  seen_.push_back(true);
}

std::string DecisionApplier::spawn_reason(const Encoded& e, const Decision& decision) {
  if (decision.kind == Decision::Kind::kReplace) return replace(e, decision);
  if (decision.ambiguous_move) return doubt_look_alike(e, decision);
  if (decision.best_other) {
    return reasons::best_unmatched(*decision.best_other, decision.distance, decision.components);
  }
  return reasons::nothing_alike(e.layer);
}

// The paper's move: the matched node leaves (uncertain if it went far) and a new one takes the
// detection.
std::string DecisionApplier::replace(const Encoded& e, const Decision& decision) {
  Tracked& old = tracker_.nodes()[decision.node];
  const auto& paper = std::get<PaperAssociation>(config_.association);  // its decision
  const bool far = decision.distance > paper.uncertain_distance;
  const std::string why =
      reasons::paper_moved(decision.components, iou(old.node.box, e.detection.box),
                           paper.tracking_iou, decision.distance);
  seen_[decision.node] = true;
  if (far) {
    old.node.state = NodeState::kUncertain;
    writer_.update(old.node, {EventKind::kUncertain, why, std::nullopt,
                              decision_figures(decision, e.detection.box)});
  } else {
    tracker_.remove(writer_, decision.node, reasons::replaced_by_new_node(why),
                    decision_figures(decision, e.detection.box));
  }
  return reasons::paper_replaces(old.node.id);
}

std::string DecisionApplier::doubt_look_alike(const Encoded& e, const Decision& decision) {
  Tracked& matched = tracker_.nodes()[decision.node];
  std::string reason = reasons::look_alike_spawn(matched.node.id, decision.distance,
                                                 decision.components, *decision.best_other);
  if (matched.node.state == NodeState::kPersistent) {
    matched.node.state = NodeState::kUncertain;
    writer_.update(matched.node,
                   {EventKind::kUncertain, reasons::look_alike_seen(decision.distance, frame_.seq),
                    std::nullopt, decision_figures(decision, e.detection.box)});
  }
  return reason;
}

void DecisionApplier::sight(int index, const Encoded& e, const Decision& decision) {
  Tracked& tracked = tracker_.nodes()[decision.node];
  seen_[decision.node] = true;
  const bool first_description = tracked.description.empty() && !e.description.empty();
  const Node before = tracked.node;
  const char* decided = decision.kind == Decision::Kind::kUpdate ? "update"
                        : decision.kind == Decision::Kind::kMove ? "move"
                                                                 : "recover";
  const std::int64_t observation = writer_.add_observation(
      index, e.detection, tracked.node.id, decided, match_score(decision.components));
  tracker_.observe(tracked, e, frame_.seq, rev_, &decision);
  tracked.node.state = NodeState::kPersistent;
  tracker_.reparent(tracked);
  if (decision.kind == Decision::Kind::kUpdate && same_state(before, tracked.node)) {
    writer_.sight(tracked.node);
  } else {
    writer_.update(tracked.node, sighting_event(e, decision, before, observation));
  }
  tracker_.clear_misses(writer_, tracked);
  tracker_.link_move(writer_, tracked, std::nullopt);  // seen: no longer a question
  tracker_.file(decision.node);
  tracker_.write_aggregates(writer_, tracked, e, &decision);
  if (mode_ == Mode::kTracking) {
    // The node that takes this one's place was seen here: no miss for it in this frame.
    if (const auto merged =
            reidentification_.seen(writer_, decision.node, first_description, rev_)) {
      seen_[*merged] = true;
    }
  }
}

EventRecord DecisionApplier::sighting_event(const Encoded& e, const Decision& decision,
                                            const Node& before, std::int64_t observation) const {
  EventRecord event{EventKind::kUpdate, "", observation,
                    decision_figures(decision, e.detection.box)};
  if (decision.kind == Decision::Kind::kUpdate) {
    event.reason = reasons::seen_at_its_place(decision.distance, decision.components);
  } else if (decision.kind == Decision::Kind::kMove) {
    event.kind = EventKind::kMove;
    event.reason = reasons::moved(decision.distance, decision.components);
    event.details["from"] = box_json(before.box);
  } else {
    event.kind = EventKind::kRecover;
    event.reason =
        reasons::seen_again(before.state, decision.distance, decision.far, decision.components);
    if (decision.far) event.details["from"] = box_json(before.box);
  }
  return event;
}

}  // namespace

std::vector<bool> apply_decisions(Tracker& tracker, Reidentification& reidentification,
                                  const UpdateConfig& config, const FrameRevision& revision,
                                  const std::vector<Encoded>& detections,
                                  const std::vector<Decision>& decisions) {
  DecisionApplier applier(tracker, reidentification, config, revision);
  for (std::size_t d = 0; d < detections.size(); ++d) {
    applier.apply(static_cast<int>(d), detections[d], decisions[d]);
  }
  return std::move(applier).seen();
}

}  // namespace lost3dsg
