// engine/tracking/absence.h: the evidence of absence — which live nodes a tracking frame with a
// camera should have seen and did not, and what becomes of them: our frustum and depth
// (frustum_absence.cpp) or the paper's visible volume (paper_volume_absence.cpp), chosen once
// from config.absence. Private to engine/tracking; docs/scene-update.md explains both.
#pragma once

#include <functional>
#include <variant>
#include <vector>

#include "engine/base/frame.h"
#include "engine/store/scene_graph.h"
#include "engine/tracking/reidentification.h"
#include "engine/tracking/tracker.h"
#include "engine/tracking/update_config.h"

namespace lost3dsg {

//! Prunes after a tracking frame with a camera: `seen[n]` tells whether the frame matched
//! nodes()[n]; the map's nodes are never pruned.
using AbsenceRule =
    std::function<void(RevisionWriter& writer, const Frame& frame, const std::vector<bool>& seen)>;

//! Ours: misses in view are counted; a node goes after a few, to the node it may have become
//! (Reidentification::gone) or removed.
AbsenceRule frustum_absence(Tracker& tracker, Reidentification& reidentification,
                            const FrustumAbsence& rule);
//! The paper's: every unseen node whose centre is in the visible volume is removed at once.
AbsenceRule paper_volume_absence(Tracker& tracker, const PaperVolumeAbsence& rule);

//! The absence rule `config` chooses. `tracker`, `reidentification` and `config` must outlive
//! it.
inline AbsenceRule absence_rule_for(Tracker& tracker, Reidentification& reidentification,
                                    const UpdateConfig& config) {
  if (const auto* paper = std::get_if<PaperVolumeAbsence>(&config.absence)) {
    return paper_volume_absence(tracker, *paper);
  }
  return frustum_absence(tracker, reidentification, std::get<FrustumAbsence>(config.absence));
}

}  // namespace lost3dsg
