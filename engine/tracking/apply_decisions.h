// engine/tracking/apply_decisions.h: one frame's association decisions written as the changes of
// its revision. Private to engine/tracking.
#pragma once

#include <vector>

#include "engine/base/frame.h"
#include "engine/store/scene_graph.h"
#include "engine/tracking/reidentification.h"
#include "engine/tracking/tracked.h"
#include "engine/tracking/tracker.h"
#include "engine/tracking/update_config.h"

namespace lost3dsg {

//! The revision a frame writes, and the mode the frame runs in.
struct FrameRevision {
  const Frame& frame;
  RevisionWriter& writer;
  Mode mode;
};

//! Applies decisions[d] to detections[d], in order: an observation for every detection, and a
//! dropped one, a pending one (a doubtful spawn waits for its confirmation), a spawn (with the
//! pending detection it confirms; the paper's replacement; a look-alike's place made doubtful), or
//! a sighting, move or recovery of a node, after which re-identification may merge a removed node
//! into it (tracking only). Returns per node of the tracker, spawned ones included, whether the
//! frame saw it: what absence must not prune.
std::vector<bool> apply_decisions(Tracker& tracker, Reidentification& reidentification,
                                  const UpdateConfig& config, const FrameRevision& revision,
                                  const std::vector<Encoded>& detections,
                                  const std::vector<Decision>& decisions);

}  // namespace lost3dsg
