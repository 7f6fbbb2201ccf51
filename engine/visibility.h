// engine/visibility.h: what one frame's camera could see — the evidence for pruning.
// World quantities are in the map frame; world_T_camera is the optical frame (z forward).
#pragma once

#include "engine/frame.h"
#include "engine/geometry.h"

namespace lost3dsg {

enum class Visibility {
  kOutOfView,    //!< outside the frustum or its range: no evidence either way
  kOccluded,     //!< in the frustum, but depth shows a nearer surface (or nothing) at that cell
  kInView,       //!< should have been seen: evidence of absence when not detected
  kSeenThrough,  //!< in view, and depth measured past the box's core: its space is empty
};

//! Whether the camera should have seen the box (kInView or kSeenThrough).
inline bool in_view(Visibility visibility) {
  return visibility == Visibility::kInView || visibility == Visibility::kSeenThrough;
}

//! The box's visibility in one frame: its centre must project inside the image (a 5% border
//! excluded) at a depth within [near, far]. With `depth`, the cell of the centre must measure a
//! surface no nearer than the box's nearest corner minus `occlusion_margin`; a cell that measured
//! nothing gives no evidence (kOccluded). kSeenThrough: the cell's ray crosses the box's core (the
//! box shrunk to half its size about its centre, so that a box a little off its object does not
//! count) and measured a surface more than `occlusion_margin` behind where it leaves the box.
Visibility visibility_of(const Box& world_box, const Camera& camera, const DepthGrid* depth,
                         double occlusion_margin);

//! The paper's visible volume: the camera-frame box of the points the depth camera sees between
//! `near` and `far` (without depth: of the frustum cut at `far`), its 8 corners moved to the world
//! frame and boxed again on the world axes.
Box paper_visible_volume(const Camera& camera, const DepthGrid* depth, double near, double far);

}  // namespace lost3dsg
