#include "eval/sim_visibility.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace lost3dsg::sim {

namespace {

// Nearest entry of a ray into any opaque thing except entity `self`.
double nearest_hit(const World& world, const Eigen::Vector3d& origin,
                   const Eigen::Vector3d& direction, int self) {
  double nearest = std::numeric_limits<double>::infinity();
  for (const Box& wall : world.walls)
    if (auto t = ray_crossing(origin, direction, wall)) nearest = std::min(nearest, t->first);
  for (std::size_t i = 0; i < world.entities.size(); ++i) {
    const Entity& e = world.entities[i];
    if (!e.present || static_cast<int>(i) == self) continue;
    if (auto t = ray_crossing(origin, direction, e.box)) nearest = std::min(nearest, t->first);
  }
  return nearest;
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
  const Eigen::Vector3d camera_P = camera.world_T_camera.inverse() * world_P;
  const double depth = camera_P.z();
  if (depth < camera.near || depth > camera.far) return std::nullopt;
  const Intrinsics& k = camera.intrinsics;
  const Eigen::Vector2d pixel = pixel_of(k, camera_P);
  if (pixel.x() < 0 || pixel.y() < 0 || pixel.x() >= k.width || pixel.y() >= k.height) {
    return std::nullopt;
  }
  return Eigen::Vector3d(pixel.x(), pixel.y(), depth);
}

double visible_fraction(const World& world, const Camera& camera, const Box& target, int self) {
  static constexpr double kFractions[] = {0.15, 0.5, 0.85};
  const Eigen::Vector3d eye = camera.world_T_camera.translation();
  int seen = 0, total = 0;
  for (double fx : kFractions)
    for (double fy : kFractions)
      for (double fz : kFractions) {
        ++total;
        const Eigen::Vector3d point =
            target.min + Eigen::Vector3d(fx, fy, fz).cwiseProduct(target.size());
        if (!project(camera, point)) continue;
        // A ray from the eye reaching the point at t = 1: anything entered before hides it.
        if (nearest_hit(world, eye, point - eye, self) < 1.0 - 1e-9) continue;
        ++seen;
      }
  return static_cast<double>(seen) / total;
}

DepthGrid render_depth(const World& world, const Camera& camera, int cols, int rows,
                       double max_depth) {
  DepthGrid grid;
  grid.cols = cols;
  grid.rows = rows;
  grid.data.resize(static_cast<std::size_t>(cols) * rows);
  const Eigen::Vector3d eye = camera.world_T_camera.translation();
  const Box shell = world.shell();
  const Intrinsics& k = camera.intrinsics;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const double u = (c + 0.5) * k.width / cols;
      const double v = (r + 0.5) * k.height / rows;
      const Eigen::Vector3d direction = ray_through(camera, u, v);
      const double depth =
          std::min(nearest_hit(world, eye, direction, -1), exit_of(eye, direction, shell));
      grid.data[static_cast<std::size_t>(r) * cols + c] =
          depth <= max_depth ? static_cast<float>(depth) : 0.0f;
    }
  return grid;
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
