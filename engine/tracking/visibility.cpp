#include "engine/tracking/visibility.h"

#include <algorithm>
#include <array>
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

// The box shrunk to `fraction` of its size about its centre.
Box shrunk(const Box& box, double fraction) {
  const Eigen::Vector3d half = (box.max - box.min) * fraction / 2;
  return {box.center() - half, box.center() + half};
}

// The camera and its depth image, as the two tests of visibility_of see them.
struct CameraView {
  const Camera& camera;
  const DepthGrid* depth;
  Eigen::Isometry3d camera_T_world = camera.world_T_camera.inverse();
  Eigen::Vector3d eye = camera.world_T_camera.translation();
  bool has_depth = depth != nullptr && depth->rows > 0 && depth->cols > 0;

  // The depth cell (column, row) of a pixel inside the image.
  std::pair<int, int> cell(double u, double v) const {
    const Intrinsics& k = camera.intrinsics;
    const int col = std::clamp(static_cast<int>(u * depth->cols / k.width), 0, depth->cols - 1);
    const int row = std::clamp(static_cast<int>(v * depth->rows / k.height), 0, depth->rows - 1);
    return {col, row};
  }
  // What a cell measured (0: nothing).
  float measured_at(std::pair<int, int> c) const {
    return depth->data[static_cast<std::size_t>(c.second) * depth->cols + c.first];
  }
  // Pixel of a camera-frame point inside the image's detectable part and the range, or nothing.
  std::optional<Eigen::Vector2d> detectable_pixel(const Eigen::Vector3d& camera_P) const {
    const Intrinsics& k = camera.intrinsics;
    const double z = camera_P.z();
    if (!(z > 0) || z < camera.near || z > camera.far) return std::nullopt;
    const Eigen::Vector2d pixel = pixel_of(k, camera_P);
    if (pixel.x() < kImageBorder * k.width || pixel.x() > (1 - kImageBorder) * k.width ||
        pixel.y() < kImageBorder * k.height || pixel.y() > (1 - kImageBorder) * k.height) {
      return std::nullopt;
    }
    return pixel;
  }
};

// Out of view, occluded or in view, by the box's sample points: the centres of its 3 x 3 x 3
// sub-boxes.
Visibility sampled_visibility(const Box& world_box, const CameraView& view,
                              const VisibilityRule& rule) {
  int in_frustum = 0, visible = 0;
  constexpr int kSamples = 27;
  for (int i = 0; i < kSamples; ++i) {
    const int x = i % 3, y = i / 3 % 3, z = i / 9;
    const Eigen::Vector3d fraction((1 + 2 * x) / 6.0, (1 + 2 * y) / 6.0, (1 + 2 * z) / 6.0);
    const Eigen::Vector3d world_P = world_box.min + fraction.cwiseProduct(world_box.size());
    const Eigen::Vector3d camera_P = view.camera_T_world * world_P;
    const std::optional<Eigen::Vector2d> pixel = view.detectable_pixel(camera_P);
    if (!pixel) continue;
    ++in_frustum;
    if (!view.has_depth) {
      ++visible;
      continue;
    }
    const float measured = view.measured_at(view.cell(pixel->x(), pixel->y()));
    if (measured <= 0) continue;  // nothing measured: not seen, nor hidden
    // Where the ray to the point enters the box, as a depth (the ray's z is 1): a surface
    // measured clearly nearer hides the point.
    const Eigen::Vector3d ray = view.camera.world_T_camera.linear() * (camera_P / camera_P.z());
    const auto crossing = ray_crossing(view.eye, ray, world_box);
    const double entry = crossing ? crossing->first : camera_P.z();
    if (measured >= entry - rule.occlusion_margin) ++visible;
  }
  if (in_frustum < rule.min_visible * kSamples) return Visibility::kOutOfView;
  if (visible < rule.min_visible * kSamples) return Visibility::kOccluded;
  return Visibility::kInView;
}

// The evidence (a log-likelihood ratio) that the box is empty, from the depth cells in the image
// rectangle of the shrunk box whose ray crosses it; nothing when the box is partly behind the
// eye or outside the image.
std::optional<double> seen_through_evidence(const Box& world_box, const CameraView& view,
                                            const VisibilityRule& rule) {
  const Intrinsics& k = view.camera.intrinsics;
  const DepthGrid& depth = *view.depth;
  const Box inner = shrunk(world_box, 0.75);
  double u_min = k.width, u_max = 0, v_min = k.height, v_max = 0;
  for (const Eigen::Vector3d& corner : corners(inner)) {
    const Eigen::Vector3d camera_P = view.camera_T_world * corner;
    if (!(camera_P.z() > 0)) return std::nullopt;
    const Eigen::Vector2d pixel = pixel_of(k, camera_P);
    u_min = std::min(u_min, pixel.x()), u_max = std::max(u_max, pixel.x());
    v_min = std::min(v_min, pixel.y()), v_max = std::max(v_max, pixel.y());
  }
  if (u_max < 0 || v_max < 0 || u_min >= k.width || v_min >= k.height) return std::nullopt;
  const auto [col_min, row_min] = view.cell(std::max(u_min, 0.0), std::max(v_min, 0.0));
  const auto [col_max, row_max] = view.cell(u_max, v_max);
  double evidence = 0;
  for (int row = row_min; row <= row_max; ++row) {
    for (int col = col_min; col <= col_max; ++col) {
      const float measured = view.measured_at({col, row});
      if (measured <= 0) continue;
      // The cell's ray: its parameter is the depth, as the cell measures it.
      const Eigen::Vector3d ray = ray_through(view.camera, (col + 0.5) * k.width / depth.cols,
                                              (row + 0.5) * k.height / depth.rows);
      if (!ray_crossing(view.eye, ray, inner)) continue;
      const auto through = ray_crossing(view.eye, ray, world_box);
      // Hidden in front of the box, or the eye inside it: no evidence either way.
      if (!through || !(through->first > 0) || measured < through->first - rule.occlusion_margin)
        continue;
      // Past the box's far side is as empty as at it: what lies beyond is not the question.
      const double span = through->second - through->first;
      const double past_entry = std::min(measured - through->first, span);
      const double sd = rule.depth_noise * through->first;
      evidence +=
          (past_entry * past_entry - (past_entry - span) * (past_entry - span)) / (2 * sd * sd);
    }
  }
  return evidence;
}

}  // namespace

Visibility visibility_of(const Box& world_box, const Camera& camera, const DepthGrid* depth,
                         const VisibilityRule& rule) {
  const CameraView view{camera, depth};
  const Visibility sampled = sampled_visibility(world_box, view, rule);
  if (sampled != Visibility::kInView || !view.has_depth) return sampled;
  const std::optional<double> evidence = seen_through_evidence(world_box, view, rule);
  if (evidence && *evidence >= rule.seen_through_evidence) return Visibility::kSeenThrough;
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
        add(back_project(k, (c + 0.5) * k.width / depth->cols, (r + 0.5) * k.height / depth->rows,
                         d));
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
