// engine/tracking/visibility.h: what one frame's camera could see — the evidence for pruning.
// World quantities are in the map frame; world_T_camera is the optical frame (z forward).
#pragma once

#include "engine/base/frame.h"
#include "engine/base/geometry.h"

namespace lost3dsg {

enum class Visibility {
  kOutOfView,    //!< mostly outside the frustum or its range: no evidence either way
  kOccluded,     //!< in the frustum, but mostly behind nearer surfaces (or unmeasured)
  kInView,       //!< should have been seen: evidence of absence when not detected
  kSeenThrough,  //!< in view, and depth measured through the box: its space is empty
};

//! Whether the camera should have seen the box (kInView or kSeenThrough).
inline bool in_view(Visibility visibility) {
  return visibility == Visibility::kInView || visibility == Visibility::kSeenThrough;
}

//! How `visibility_of` judges a box: the thresholds of ViewConfig (update_config.h,
//! visibility_rule).
struct VisibilityRule {
  double occlusion_margin;  //!< metres in front of the box that still count as "it"
  double min_visible;       //!< fraction of the box's sample points that must be in view
  double depth_noise;       //!< sd of a depth cell, relative to the depth it measured
  //! log-likelihood ratio of "its space is empty" over "it is there" for kSeenThrough
  double seen_through_evidence;
};

//! The box's visibility in one frame, judged at its 27 sample points (the centres of its
//! 3 x 3 x 3 sub-boxes), as a detector sees a part of an object. kOutOfView: fewer than
//! `min_visible` of them project inside the image (a 5% border excluded) at a depth within
//! [near, far]. With `depth`, a point is seen when its cell measured a surface no more than
//! `occlusion_margin` nearer than where the point's ray enters the box (a cell that measured
//! nothing sees nothing). kOccluded: fewer than `min_visible` of the points seen. kInView
//! otherwise, or kSeenThrough: the depth of the cells whose ray crosses the box (shrunk to 3/4
//! about its centre, so that a box a little off its object does not count) and is not hidden
//! before it tells that the box is empty with at least `seen_through_evidence`: the summed
//! log-likelihood ratio of "the ray met a surface where it leaves the box, or beyond" over "it met
//! the object where it enters the box", each with Gaussian noise of sd `depth_noise` x depth.
//! So an object resting on a table, whose absence leaves only the table just below it, is seen
//! gone when its box is tall enough against the noise or covers enough cells.
Visibility visibility_of(const Box& world_box, const Camera& camera, const DepthGrid* depth,
                         const VisibilityRule& rule);

//! The paper's visible volume: the camera-frame box of the points the depth camera sees between
//! `near` and `far` (without depth: of the frustum cut at `far`), its 8 corners moved to the world
//! frame and boxed again on the world axes.
Box paper_visible_volume(const Camera& camera, const DepthGrid* depth, double near, double far);

}  // namespace lost3dsg
