// engine/geometry.h: axis-aligned boxes and poses in the world (map) frame, metres.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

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

//! Volume of the intersection of two boxes (0 when disjoint).
double intersection_volume(const Box& a, const Box& b);
//! 3D intersection over union; 0 when both boxes are degenerate.
double iou(const Box& a, const Box& b);

}  // namespace lost3dsg
