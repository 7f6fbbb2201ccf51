#include "eval/sim_visibility.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace lost3dsg::sim {

namespace {

// project() with the camera's inverse pose computed once by the caller for many points.
std::optional<Eigen::Vector3d> project_from(const Camera& camera,
                                            const Eigen::Isometry3d& camera_T_world,
                                            const Eigen::Vector3d& world_P) {
  const Eigen::Vector3d camera_P = camera_T_world * world_P;
  const double depth = camera_P.z();
  if (depth < camera.near || depth > camera.far) return std::nullopt;
  const Intrinsics& k = camera.intrinsics;
  const Eigen::Vector2d pixel = pixel_of(k, camera_P);
  if (pixel.x() < 0 || pixel.y() < 0 || pixel.x() >= k.width || pixel.y() >= k.height) {
    return std::nullopt;
  }
  return Eigen::Vector3d(pixel.x(), pixel.y(), depth);
}

// The opaque boxes (walls, present entities but `self`) that may hide a point of `target` from
// `eye`: those overlapping the box spanned by both, which holds every segment from the eye into
// the target. Testing only these gives what testing all would, at a fraction of the cost.
std::vector<const Box*> occluders_between(const World& world, const Eigen::Vector3d& eye,
                                          const Box& target, int self) {
  constexpr double kSlack = 1e-6;
  const Eigen::Vector3d lo = target.min.cwiseMin(eye).array() - kSlack;
  const Eigen::Vector3d hi = target.max.cwiseMax(eye).array() + kSlack;
  auto overlaps = [&](const Box& box) {
    return (box.min.array() <= hi.array()).all() && (lo.array() <= box.max.array()).all();
  };
  std::vector<const Box*> out;
  for (const Box& wall : world.walls)
    if (overlaps(wall)) out.push_back(&wall);
  for (std::size_t i = 0; i < world.entities.size(); ++i) {
    const Entity& e = world.entities[i];
    if (e.present && static_cast<int>(i) != self && overlaps(e.box)) out.push_back(&e.box);
  }
  return out;
}

}  // namespace

std::optional<std::pair<Eigen::Vector2d, Eigen::Vector2d>> image_rectangle(
    const Camera& camera, const Eigen::Isometry3d& camera_T_world, const Box& box,
    double min_depth) {
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
  for (int corner = 0; corner < 8; ++corner) {
    const Eigen::Vector3d world_P((corner & 1 ? box.max : box.min).x(),
                                  (corner & 2 ? box.max : box.min).y(),
                                  (corner & 4 ? box.max : box.min).z());
    const Eigen::Vector3d camera_P = camera_T_world * world_P;
    if (camera_P.z() < min_depth) return std::nullopt;
    const Eigen::Vector2d pixel = pixel_of(camera.intrinsics, camera_P);
    lo = lo.cwiseMin(pixel);
    hi = hi.cwiseMax(pixel);
  }
  return std::pair{lo, hi};
}

namespace {

// The cells of a cols x rows grid over the image whose centre rays may enter `box`: all of them
// when a corner of the box is not in front of the camera, else those whose centre lies in the
// rectangle spanned by the corners' pixels (the image of a box in front of the camera lies in
// the hull of its corners' images), widened by a pixel against rounding; empty when outside.
struct CellRange {
  int col_min = 0, col_max = -1, row_min = 0, row_max = -1;
};

CellRange cells_covered(const Camera& camera, const Eigen::Isometry3d& camera_T_world,
                        const Box& box, int cols, int rows) {
  const Intrinsics& k = camera.intrinsics;
  const auto image = image_rectangle(camera, camera_T_world, box, 1e-3);
  if (!image) return CellRange{0, cols - 1, 0, rows - 1};
  const auto& [lo, hi] = *image;
  // Cell c's centre is at (c + 0.5) * width / cols.
  auto first = [](double pixel, double cell_size) {
    return static_cast<int>(std::ceil((pixel - 1.0) / cell_size - 0.5));
  };
  auto last = [](double pixel, double cell_size) {
    return static_cast<int>(std::floor((pixel + 1.0) / cell_size - 0.5));
  };
  const double cell_width = static_cast<double>(k.width) / cols;
  const double cell_height = static_cast<double>(k.height) / rows;
  CellRange out;
  out.col_min = std::max(0, first(lo.x(), cell_width));
  out.col_max = std::min(cols - 1, last(hi.x(), cell_width));
  out.row_min = std::max(0, first(lo.y(), cell_height));
  out.row_max = std::min(rows - 1, last(hi.y(), cell_height));
  return out;
}

// Distance parameter at which a ray from inside `box` leaves it.
double exit_of(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, const Box& box) {
  double t_exit = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (direction[a] > 1e-12) t_exit = std::min(t_exit, (box.max[a] - origin[a]) / direction[a]);
    if (direction[a] < -1e-12) t_exit = std::min(t_exit, (box.min[a] - origin[a]) / direction[a]);
  }
  return std::max(t_exit, 0.0);
}

}  // namespace

Camera look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
               const Intrinsics& intrinsics, double near, double far) {
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Camera camera;
  camera.world_T_camera.linear().col(0) = x;
  camera.world_T_camera.linear().col(1) = y;
  camera.world_T_camera.linear().col(2) = z;
  camera.world_T_camera.translation() = eye;
  camera.intrinsics = intrinsics;
  camera.near = near;
  camera.far = far;
  return camera;
}

std::optional<Eigen::Vector3d> project(const Camera& camera, const Eigen::Vector3d& world_P) {
  return project_from(camera, camera.world_T_camera.inverse(), world_P);
}

Sighting sighting(const World& world, const Camera& camera, const Box& target, int self) {
  static constexpr double kFractions[] = {0.15, 0.5, 0.85};
  const Eigen::Vector3d eye = camera.world_T_camera.translation();
  const Eigen::Isometry3d camera_T_world = camera.world_T_camera.inverse();
  std::vector<Eigen::Vector3d> in_frustum;
  for (double fx : kFractions)
    for (double fy : kFractions)
      for (double fz : kFractions) {
        const Eigen::Vector3d point =
            target.min + Eigen::Vector3d(fx, fy, fz).cwiseProduct(target.size());
        if (project_from(camera, camera_T_world, point)) in_frustum.push_back(point);
      }
  constexpr int kSamples = 27;
  if (in_frustum.empty()) return {};
  const std::vector<const Box*> occluders = occluders_between(world, eye, target, self);
  int seen = 0;
  for (const Eigen::Vector3d& point : in_frustum) {
    // A ray from the eye reaching the point at t = 1: anything entered before hides it.
    const bool hidden = std::any_of(occluders.begin(), occluders.end(), [&](const Box* box) {
      const auto t = ray_crossing(eye, point - eye, *box);
      return t && t->first < 1.0 - 1e-9;
    });
    seen += hidden ? 0 : 1;
  }
  return {static_cast<double>(in_frustum.size()) / kSamples, static_cast<double>(seen) / kSamples};
}

RenderedView render_view(const World& world, const Camera& camera, int cols, int rows,
                         double max_depth, double centre) {
  RenderedView view;
  DepthGrid& grid = view.depth;
  grid.cols = cols;
  grid.rows = rows;
  grid.data.resize(static_cast<std::size_t>(cols) * rows);
  view.hit.assign(grid.data.size(), kHitShell);
  view.face.assign(grid.data.size(), 0);
  const Eigen::Vector3d eye = camera.world_T_camera.translation();
  const Intrinsics& k = camera.intrinsics;
  std::vector<Eigen::Vector3d> directions;
  directions.reserve(grid.data.size());
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c)
      directions.push_back(
          ray_through(camera, (c + centre) * k.width / cols, (r + centre) * k.height / rows));
  // The nearest entry into anything opaque per cell: each box is tried on the cells its image
  // can cover only, which changes nothing but the time.
  std::vector<double> nearest(grid.data.size(), std::numeric_limits<double>::infinity());
  const Eigen::Isometry3d camera_T_world = camera.world_T_camera.inverse();
  auto cast = [&](const Box& box, int hit) {
    const CellRange range = cells_covered(camera, camera_T_world, box, cols, rows);
    for (int r = range.row_min; r <= range.row_max; ++r)
      for (int c = range.col_min; c <= range.col_max; ++c) {
        const std::size_t cell = static_cast<std::size_t>(r) * cols + c;
        if (auto t = ray_crossing(eye, directions[cell], box); t && t->first < nearest[cell]) {
          nearest[cell] = t->first;
          view.hit[cell] = hit;
        }
      }
  };
  for (const Box& wall : world.walls) cast(wall, kHitWall);
  for (std::size_t i = 0; i < world.entities.size(); ++i)
    if (world.entities[i].present) cast(world.entities[i].box, static_cast<int>(i));
  const Box shell = world.shell();
  for (std::size_t cell = 0; cell < grid.data.size(); ++cell) {
    const double exit = exit_of(eye, directions[cell], shell);
    if (exit < nearest[cell]) view.hit[cell] = kHitShell;
    const double depth = std::min(nearest[cell], exit);
    grid.data[cell] = depth <= max_depth ? static_cast<float>(depth) : 0.0f;
    // The face entered: the axis along which the hit point lies on the box's boundary.
    const Eigen::Vector3d point = eye + depth * directions[cell];
    const Box* box = view.hit[cell] >= 0 ? &world.entities[view.hit[cell]].box : &shell;
    double best = std::numeric_limits<double>::infinity();
    for (int axis = 0; axis < 3; ++axis) {
      const double off =
          std::min(std::abs(point[axis] - box->min[axis]), std::abs(point[axis] - box->max[axis]));
      if (off < best) {
        best = off;
        view.face[cell] = static_cast<std::uint8_t>(axis);
      }
    }
  }
  return view;
}

DepthGrid render_depth(const World& world, const Camera& camera, int cols, int rows,
                       double max_depth) {
  return render_view(world, camera, cols, rows, max_depth, 0.5).depth;
}

bool place_in_view(const Camera& camera, const DepthGrid* depth, const Box& place) {
  const auto pixel = project(camera, place.center());
  if (!pixel) return false;
  if (!depth || depth->rows <= 0 || depth->cols <= 0) return true;
  const Intrinsics& k = camera.intrinsics;
  const int c =
      std::clamp(static_cast<int>((*pixel)[0] * depth->cols / k.width), 0, depth->cols - 1);
  const int r =
      std::clamp(static_cast<int>((*pixel)[1] * depth->rows / k.height), 0, depth->rows - 1);
  const std::size_t cell = static_cast<std::size_t>(r) * depth->cols + c;
  if (cell >= depth->data.size()) return true;
  const double measured = depth->data[cell];
  // The place's own surface is up to half its extent nearer than its centre; 0.1 m for noise.
  const double margin = 0.5 * place.size().maxCoeff() + 0.1;
  return measured <= 0 || measured >= (*pixel)[2] - margin;
}

void fill_in_view_seqs(Truth& truth, const std::vector<FrameView>& frames) {
  for (std::size_t e = 0; e < truth.events.size(); ++e) {
    TruthEvent& event = truth.events[e];
    if (event.in_view_seqs) continue;
    std::optional<std::int64_t> next;
    for (std::size_t k = e + 1; k < truth.events.size() && !next; ++k)
      if (truth.events[k].id == event.id) next = truth.events[k].seq;
    std::vector<std::int64_t> seqs;
    for (const FrameView& frame : frames) {
      if (frame.seq < event.seq || (next && frame.seq >= *next) || !frame.camera) continue;
      if (place_in_view(*frame.camera, frame.depth ? &*frame.depth : nullptr, event.box))
        seqs.push_back(frame.seq);
    }
    event.in_view_seqs = std::move(seqs);
  }
}

}  // namespace lost3dsg::sim
