#include "engine/visibility.h"

#include <algorithm>
#include <array>
#include <limits>
#include <optional>
#include <utility>

namespace lost3dsg {

namespace {

constexpr double kImageBorder = 0.05;  // fraction of width/height where detectors miss objects

std::array<Eigen::Vector3d, 8> corners(const Box& box) {
  std::array<Eigen::Vector3d, 8> result;
  for (int i = 0; i < 8; ++i) {
    result[i] = {(i & 1) ? box.max.x() : box.min.x(), (i & 2) ? box.max.y() : box.min.y(),
                 (i & 4) ? box.max.z() : box.min.z()};
  }
  return result;
}

Box bounding_box(const std::array<Eigen::Vector3d, 8>& points) {
  Box box{points[0], points[0]};
  for (const Eigen::Vector3d& p : points) {
    box.min = box.min.cwiseMin(p);
    box.max = box.max.cwiseMax(p);
  }
  return box;
}

Eigen::Vector3d back_project(const Intrinsics& k, double u, double v, double depth) {
  return {(u - k.cx) / k.fx * depth, (v - k.cy) / k.fy * depth, depth};
}

// The box shrunk to half its size about its centre.
Box core_of(const Box& box) {
  const Eigen::Vector3d quarter = (box.max - box.min) / 4;
  return {box.center() - quarter, box.center() + quarter};
}

}  // namespace

Visibility visibility_of(const Box& world_box, const Camera& camera, const DepthGrid* depth,
                         double occlusion_margin) {
  const Eigen::Isometry3d camera_T_world = camera.world_T_camera.inverse();
  const Eigen::Vector3d camera_P_center = camera_T_world * world_box.center();
  const double z = camera_P_center.z();
  if (z < camera.near || z > camera.far) return Visibility::kOutOfView;
  const Intrinsics& k = camera.intrinsics;
  const double u = k.fx * camera_P_center.x() / z + k.cx;
  const double v = k.fy * camera_P_center.y() / z + k.cy;
  if (u < kImageBorder * k.width || u > (1 - kImageBorder) * k.width ||
      v < kImageBorder * k.height || v > (1 - kImageBorder) * k.height) {
    return Visibility::kOutOfView;
  }
  if (depth == nullptr || depth->rows == 0 || depth->cols == 0) return Visibility::kInView;
  const int col = std::clamp(static_cast<int>(u * depth->cols / k.width), 0, depth->cols - 1);
  const int row = std::clamp(static_cast<int>(v * depth->rows / k.height), 0, depth->rows - 1);
  const float measured = depth->data[static_cast<std::size_t>(row) * depth->cols + col];
  if (measured <= 0) return Visibility::kOccluded;  // nothing measured: no evidence
  double nearest = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& corner : corners(world_box)) {
    nearest = std::min(nearest, (camera_T_world * corner).z());
  }
  if (measured < nearest - occlusion_margin) return Visibility::kOccluded;
  // The cell's ray, camera_P = z * ray: its z is 1, so the ray's parameter is the depth z along
  // the optical axis, as the cell measures it.
  const Eigen::Vector3d ray =
      back_project(k, (col + 0.5) * k.width / depth->cols, (row + 0.5) * k.height / depth->rows, 1);
  const std::optional<std::pair<double, double>> crossing =
      ray_crossing(camera.world_T_camera.translation(), camera.world_T_camera.linear() * ray,
                   core_of(world_box));
  if (crossing && measured > crossing->second + occlusion_margin) return Visibility::kSeenThrough;
  return Visibility::kInView;
}

Box paper_visible_volume(const Camera& camera, const DepthGrid* depth, double near, double far) {
  const Intrinsics& k = camera.intrinsics;
  Box camera_box;
  bool any = false;
  auto add = [&](const Eigen::Vector3d& p) {
    camera_box.min = any ? camera_box.min.cwiseMin(p) : p;
    camera_box.max = any ? camera_box.max.cwiseMax(p) : p;
    any = true;
  };
  if (depth != nullptr && depth->rows > 0 && depth->cols > 0) {
    for (int r = 0; r < depth->rows; ++r) {
      for (int c = 0; c < depth->cols; ++c) {
        const double d = depth->data[static_cast<std::size_t>(r) * depth->cols + c];
        if (d < near || d > far) continue;
        add(back_project(k, (c + 0.5) * k.width / depth->cols, (r + 0.5) * k.height / depth->rows, d));
      }
    }
  } else {
    for (double d : {near, far}) {
      for (double u : {0.0, static_cast<double>(k.width)}) {
        for (double v : {0.0, static_cast<double>(k.height)}) add(back_project(k, u, v, d));
      }
    }
  }
  if (!any) return Box{camera.world_T_camera.translation(), camera.world_T_camera.translation()};
  std::array<Eigen::Vector3d, 8> world_corners = corners(camera_box);
  for (Eigen::Vector3d& p : world_corners) p = camera.world_T_camera * p;
  return bounding_box(world_corners);
}

}  // namespace lost3dsg
