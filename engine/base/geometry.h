// engine/base/geometry.h: axis-aligned boxes and poses in the world (map) frame, metres.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <utility>

namespace lost3dsg {

//! An axis-aligned box; valid when every component is finite and max >= min.
struct Box {
  Eigen::Vector3d min = Eigen::Vector3d::Zero();
  Eigen::Vector3d max = Eigen::Vector3d::Zero();

  Eigen::Vector3d center() const { return 0.5 * (min + max); }
  Eigen::Vector3d size() const { return max - min; }
  double volume() const { return size().prod(); }
  bool contains(const Eigen::Vector3d& world_P) const {
    return (world_P.array() >= min.array()).all() && (world_P.array() <= max.array()).all();
  }
  bool operator==(const Box&) const = default;
};

//! The parameters t >= 0 at which the ray origin + t * direction enters and leaves `box` (enter
//! is 0 when the origin is inside), nullopt when the ray misses it (the slab method). Inline:
//! the simulator, which links no engine core, renders its depth with it.
inline std::optional<std::pair<double, double>> ray_crossing(const Eigen::Vector3d& origin,
                                                             const Eigen::Vector3d& direction,
                                                             const Box& box) {
  double enter = 0, leave = std::numeric_limits<double>::infinity();
  for (int axis = 0; axis < 3; ++axis) {
    if (std::abs(direction[axis]) < 1e-12) {
      if (origin[axis] < box.min[axis] || origin[axis] > box.max[axis]) return std::nullopt;
      continue;
    }
    double a = (box.min[axis] - origin[axis]) / direction[axis];
    double b = (box.max[axis] - origin[axis]) / direction[axis];
    if (a > b) std::swap(a, b);
    enter = std::max(enter, a);
    leave = std::min(leave, b);
    if (enter > leave) return std::nullopt;
  }
  return std::make_pair(enter, leave);
}

//! Volume of the intersection of two boxes (0 when disjoint).
double intersection_volume(const Box& a, const Box& b);
//! 3D intersection over union; 0 when both boxes are degenerate.
double iou(const Box& a, const Box& b);

}  // namespace lost3dsg
