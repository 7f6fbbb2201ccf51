// engine/tracking/association.h: which node, if any, each detection of a frame is — ours
// (ours_association.cpp) or the paper's (paper_association.cpp), chosen once from
// config.association. Private to engine/tracking; docs/scene-update.md explains both.
#pragma once

#include <functional>
#include <variant>
#include <vector>

#include "engine/base/frame.h"
#include "engine/tracking/tracked.h"
#include "engine/tracking/tracker.h"
#include "engine/tracking/update_config.h"

namespace lost3dsg {

//! One decision per detection, in their order, for a frame in `mode`. Reads the tracker's nodes
//! and changes none of them: the decisions are applied afterwards.
using Associator =
    std::function<std::vector<Decision>(const std::vector<Encoded>& detections, Mode mode)>;

//! Our association: one-to-one by maximal utility, spatially gated; a far match is a move.
Associator ours_association(Tracker& tracker, const MatchConfig& match,
                            const OursAssociation& rule);
//! The paper's association: the best match among persistent nodes, many detections to a node.
Associator paper_association(Tracker& tracker, const PaperAssociation& rule);

//! The association `config` chooses. `tracker` and `config` must outlive it.
inline Associator association_for(Tracker& tracker, const UpdateConfig& config) {
  if (const auto* paper = std::get_if<PaperAssociation>(&config.association)) {
    return paper_association(tracker, *paper);
  }
  return ours_association(tracker, config.match, std::get<OursAssociation>(config.association));
}

}  // namespace lost3dsg
