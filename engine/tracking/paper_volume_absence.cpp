// The paper: the visible volume is the world box around what the camera sees between near and
// far; every live node not seen whose centre is inside it is removed at once.
#include "engine/tracking/absence.h"
#include "engine/tracking/reasons.h"

namespace lost3dsg {

AbsenceRule paper_volume_absence(Tracker& tracker, const PaperVolumeAbsence& rule) {
  return
      [&tracker, &rule](RevisionWriter& writer, const Frame& frame, const std::vector<bool>& seen) {
        const Box volume = paper_visible_volume(
            *frame.camera, frame.depth ? &*frame.depth : nullptr, rule.near, rule.far);
        std::vector<Tracked>& nodes = tracker.nodes();
        for (std::size_t n = 0; n < nodes.size(); ++n) {
          Tracked& t = nodes[n];
          if (!Tracker::live(t) || seen[n] || t.node.name || !volume.contains(t.node.box.center()))
            continue;
          tracker.remove(writer, n, reasons::paper_volume(t.node.state == NodeState::kUncertain),
                         {{"volume", box_json(volume)}});
        }
      };
}

}  // namespace lost3dsg
