// engine/visibility.h: what one frame's camera could see — the evidence for pruning.
// World quantities are in the map frame; world_T_camera is the optical frame (z forward).
#pragma once

#include "engine/frame.h"
#include "engine/geometry.h"

namespace lost3dsg {

enum class Visibility {
  kOutOfView,    //!< mostly outside the frustum or its range: no evidence either way
  kOccluded,     //!< in the frustum, but mostly behind nearer surfaces (or unmeasured)
  kInView,       //!< should have been seen: evidence of absence when not detected
  kSeenThrough,  //!< in view, and depth measured past the box's core: its space is empty
};

//! Whether the camera should have seen the box (kInView or kSeenThrough).
inline bool in_view(Visibility visibility) {
  return visibility == Visibility::kInView || visibility == Visibility::kSeenThrough;
}

//! The box's visibility in one frame, judged at its 27 sample points (the centres of its
//! 3 x 3 x 3 sub-boxes), as a detector sees a part of an object. kOutOfView: fewer than
//! `min_visible` of them project inside the image (a 5% border excluded) at a depth within
//! [near, far]. With `depth`, a point is seen when its cell measured a surface no more than
//! `occlusion_margin` nearer than where the point's ray enters the box (a cell that measured
//! nothing sees nothing). kOccluded: fewer than `min_visible` of the points seen. kInView
//! otherwise, or kSeenThrough: the ray of the centre's cell crosses the box's core (the box shrunk
//! to half its size about its centre, so that a box a little off its object does not count) and
//! measured a surface more than `occlusion_margin` behind where it leaves the core.
Visibility visibility_of(const Box& world_box, const Camera& camera, const DepthGrid* depth,
                         double occlusion_margin, double min_visible);

//! The paper's visible volume: the camera-frame box of the points the depth camera sees between
//! `near` and `far` (without depth: of the frustum cut at `far`), its 8 corners moved to the world
//! frame and boxed again on the world axes.
Box paper_visible_volume(const Camera& camera, const DepthGrid* depth, double near, double far);

}  // namespace lost3dsg
