// The paper: exploration updates the first persistent object with LSF > tau and enough overlap;
// tracking takes the best LSF > tau among persistent objects with a description embedding and
// keeps it only if the boxes overlap, else replaces it by a new node.
#include "engine/tracking/association.h"

namespace lost3dsg {

namespace {

Decision paper_decision(Tracker& tracker, const PaperAssociation& rule, const Encoded& e,
                        Mode mode) {
  std::vector<Tracked>& nodes = tracker.nodes();
  Decision decision;
  decision.kind = Decision::Kind::kSpawn;
  std::optional<double> best;
  for (std::size_t n = 0; n < nodes.size(); ++n) {
    Tracked& t = nodes[n];
    if (t.node.state != NodeState::kPersistent || t.node.layer != e.layer || t.node.name) continue;
    if (mode == Mode::kTracking && t.description.empty()) continue;
    LsfComponents c = lsf(e.attributes, t.lsf_view(), tracker.options());
    if (!c.total || *c.total <= rule.tau) continue;
    if (mode == Mode::kExploration) {
      if (iou(t.node.box, e.detection.box) < rule.exploration_iou) continue;
      decision = Decision{};
      decision.kind = Decision::Kind::kUpdate;
      decision.node = n;
      decision.components = c;
      break;  // the first, not the best
    }
    if (!best || *c.total > *best) {
      best = c.total;
      decision = Decision{};
      decision.kind = Decision::Kind::kUpdate;
      decision.node = n;
      decision.components = c;
    }
  }
  if (decision.kind == Decision::Kind::kUpdate) {
    const Box& old_box = nodes[decision.node].node.box;
    decision.distance = (old_box.center() - e.detection.box.center()).norm();
    if (mode == Mode::kTracking && iou(old_box, e.detection.box) < rule.tracking_iou) {
      decision.kind = Decision::Kind::kReplace;
    }
  }
  return decision;
}

}  // namespace

Associator paper_association(Tracker& tracker, const PaperAssociation& rule) {
  return [&tracker, &rule](const std::vector<Encoded>& detections, Mode mode) {
    std::vector<Decision> decisions(detections.size());
    for (std::size_t d = 0; d < detections.size(); ++d) {
      decisions[d] = paper_decision(tracker, rule, detections[d], mode);
    }
    return decisions;
  };
}

}  // namespace lost3dsg
