// eval/sim_visibility.h: what a camera sees: frustum, range, occlusion, a coarse depth grid.
// Cameras are engine Camera values (world_T_camera of the optical frame: z forward, x right,
// y down). Depth is measured along the optical axis, as in docs/ingest-format.md.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

#include "engine/base/frame.h"
#include "engine/base/geometry.h"
#include "eval/truth.h"
#include "eval/world.h"

namespace lost3dsg::sim {

//! A camera at `world_P_eye` looking at `world_P_target`, image x to the right of the view
//! direction and y towards the floor (world z up). The two points must differ and the view
//! must not be vertical.
Camera look_at(const Eigen::Vector3d& world_P_eye, const Eigen::Vector3d& world_P_target,
               const Intrinsics& intrinsics, double near, double far);

//! The pixel of a world point and its depth along the optical axis, if the point is in front of
//! the camera, inside the image and within [near, far].
std::optional<Eigen::Vector3d> project(const Camera& camera, const Eigen::Vector3d& world_P);

//! The rectangle (lowest, highest pixel) spanned by the images of `box`'s eight corners; nullopt
//! when a corner is less than `min_depth` in front of the camera. The image of a box wholly in
//! front of the camera lies inside it.
std::optional<std::pair<Eigen::Vector2d, Eigen::Vector2d>> image_rectangle(
    const Camera& camera, const Eigen::Isometry3d& camera_T_world, const Box& box,
    double min_depth);

//! How much of a box a camera takes in, as fractions (0..1) of sample points spread through it.
struct Sighting {
  double in_frustum = 0;  //!< inside the frustum and range
  double visible = 0;     //!< of those, not hidden behind a wall, surface or present object
};

//! The sighting of `target`. Entity `self` (the target's own entity, -1 for none) never hides
//! its own points.
Sighting sighting(const World& world, const Camera& camera, const Box& target, int self);

//! sighting(...).visible: the fraction the simulator's detector needs (min_visible).
inline double visible_fraction(const World& world, const Camera& camera, const Box& target,
                               int self) {
  return sighting(world, camera, target, self).visible;
}

//! What render_view() saw in a cell besides an entity.
inline constexpr int kHitWall = -1;   //!< an inner wall
inline constexpr int kHitShell = -2;  //!< the floor, the ceiling or an outer wall

//! A rendered image: per cell its depth, what it shows (an entity index, kHitWall or kHitShell)
//! and the axis (0 x, 1 y, 2 z) of the face the ray entered.
struct RenderedView {
  DepthGrid depth;
  std::vector<int> hit;
  std::vector<std::uint8_t> face;
};

//! Renders rows x cols cells by casting one ray through each cell at `centre` (0.5: the cell's
//! middle; 0: pixel (c, r) at u = c, v = r, the pinhole convention of a full-resolution image)
//! against the walls, entities and room shell; cells farther than `max_depth` read 0.
RenderedView render_view(const World& world, const Camera& camera, int cols, int rows,
                         double max_depth, double centre);

//! The depth of render_view(..., 0.5): the coarse depth grid of docs/ingest-format.md.
DepthGrid render_depth(const World& world, const Camera& camera, int cols, int rows,
                       double max_depth);

//! Whether a place was in view judged from a frame alone (no world): the box centre projects
//! into the image within range and, when a depth grid is given, the grid does not show a
//! surface clearly nearer than the box in that cell. Used by eval when truth.json lacks the
//! simulator's own record (events' "in_view_seqs").
bool place_in_view(const Camera& camera, const DepthGrid* depth, const Box& place);

//! What a frame tells about visibility.
struct FrameView {
  std::int64_t seq = 0;
  std::optional<Camera> camera;  //!< a frame without a camera sees nothing
  std::optional<DepthGrid> depth;
};

//! Fills in_view_seqs of the events that lack it from the frames (place_in_view), for every
//! frame from the event's seq up to the same object's next event; events that have it are kept.
void fill_in_view_seqs(Truth& truth, const std::vector<FrameView>& frames);

}  // namespace lost3dsg::sim
