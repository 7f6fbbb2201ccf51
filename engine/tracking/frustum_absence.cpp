// Ours: a node in the camera's frustum and range, not hidden (ViewConfig), and not detected
// counts a miss (more when depth passes through its place); after remove_after_misses in a row
// (fewer for an uncertain node) it is gone.
#include "engine/tracking/absence.h"
#include "engine/tracking/reasons.h"

namespace lost3dsg {

AbsenceRule frustum_absence(Tracker& tracker, Reidentification& reidentification,
                            const FrustumAbsence& rule) {
  return [&tracker, &reidentification, &rule](RevisionWriter& writer, const Frame& frame,
                                              const std::vector<bool>& seen) {
    // Only nodes within the camera's range can be in view.
    for (std::size_t n : tracker.in_camera_range(*frame.camera)) {
      Tracked& t = tracker.nodes()[n];
      if (!Tracker::live(t) || seen[n] || t.node.name) continue;
      const Visibility visibility = tracker.visibility_in(tracker.resting_box(t), frame);
      if (!in_view(visibility)) continue;  // out of view or hidden: no evidence either way
      // Depth that passes through its place says more than a missed detection alone.
      t.misses += visibility == Visibility::kSeenThrough ? rule.seen_through_misses : 1;
      const bool uncertain = t.node.state == NodeState::kUncertain;
      const int limit = uncertain ? rule.uncertain_remove_after_misses : rule.remove_after_misses;
      if (t.misses < limit) {
        writer.set_misses(t.node.id, t.misses);
        continue;
      }
      reidentification.gone(writer, n, reasons::not_detected(t.misses, frame.seq, uncertain),
                            {{"misses", t.misses}});
    }
  };
}

}  // namespace lost3dsg
