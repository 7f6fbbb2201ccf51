// engine/perception/perception.h: one detection's pixels (an instance mask over a depth image,
// and the colour image under it) to the object's box in the world frame and its colour
// (docs/perception.md).
// The steps: the mask eroded (OpenCV), so that edge pixels that bleed onto the background are
// dropped; its depth pixels back-projected to the world (Eigen); then PCL: a voxel grid, a
// statistical outlier filter, and Euclidean clusters above the cloud's lowest layer (the surface
// the object stands on, which a mask that spills onto it joins to the object), of which the one
// under the mask's centre is kept (a mask that spills onto the table behind is the common
// failure); the box over the whole mask's points near that cluster, axis-aligned in the world
// frame and reaching down to the lowest layer, and the oriented box by PCL's moment of inertia
// estimation. The colour:
// k-means in CIELAB over the colour pixels under the eroded mask (OpenCV), the largest cluster's
// centre.
// This header names no PCL or OpenCV type: the room is linked by the programs that perceive
// (the perception module that ingest loads, ingest/perception_module.h), and no other.
// Thread safety: perceive() is pure and may run on any thread.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "engine/base/frame.h"

namespace lost3dsg::perception {

//! An instance mask: rows x cols pixels, non-zero where the object is, row-major, top row first.
struct Mask {
  int rows = 0;
  int cols = 0;
  std::vector<std::uint8_t> pixels;
};

//! The box of a mask's pixels that are on: {u_min, v_min, u_max, v_max}, the max one past the
//! last column and row; nullopt when none is on.
inline std::optional<std::array<int, 4>> pixel_box_of(const Mask& mask) {
  std::array<int, 4> box{mask.cols, mask.rows, 0, 0};
  for (int v = 0; v < mask.rows; ++v) {
    for (int u = 0; u < mask.cols; ++u) {
      if (mask.pixels[static_cast<std::size_t>(v) * mask.cols + u] == 0) continue;
      box = {std::min(box[0], u), std::min(box[1], v), std::max(box[2], u + 1),
             std::max(box[3], v + 1)};
    }
  }
  if (box[2] <= box[0]) return std::nullopt;
  return box;
}

//! An 8-bit sRGB image: rows x cols pixels of 3 samples (R, G, B), row-major, top row first.
struct RgbImage {
  int rows = 0;
  int cols = 0;
  std::vector<std::uint8_t> samples;
};

//! How perceive() filters (config group "perception", docs/perception.md).
struct Settings {
  int erode_pixels = 2;             //!< the mask's edge dropped, in pixels (a 3 x 3 cross each)
  double voxel_size = 0.02;         //!< metres: the voxel grid's leaf
  int outlier_neighbours = 16;      //!< the statistical filter's k nearest points
  double outlier_deviations = 2.0;  //!< ... a point farther than mean + this x stddev goes
  double cluster_gap = 0.03;        //!< metres: points closer than this are one cluster
  double support_layer = 0.02;      //!< metres: the cloud's lowest layer, left out of clusters
  int min_points = 5;               //!< fewer points with depth under the mask: no box
  int colour_clusters = 3;          //!< k of the colour k-means
  bool operator==(const Settings&) const = default;
};

//! A box turned in the world: its centre, world_R_box (the box's axes as columns) and its edge
//! lengths along them.
struct OrientedBox {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Matrix3d world_R_box = Eigen::Matrix3d::Identity();
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
};

//! What perceive() found.
struct Object {
  Box box;               //!< axis-aligned in the world frame, over the kept cluster
  OrientedBox oriented;  //!< PCL's oriented bounding box of the kept cluster
  //! The dominant colour under the eroded mask, sRGB in [0, 1]; nullopt without a colour image.
  std::optional<Eigen::Vector3d> rgb;
  int mask_pixels = 0;  //!< after erosion
  int points = 0;       //!< mask pixels with depth
  int kept_points = 0;  //!< in the kept cluster, after the voxel grid and the outlier filter
};

//! The clouds of each step, for pictures and tests (docs/perception.md draws them).
struct Steps {
  std::vector<Eigen::Vector3f> masked;    //!< back-projected, before any filter
  std::vector<Eigen::Vector3f> filtered;  //!< after the voxel grid and the outlier filter
  std::vector<Eigen::Vector3f> kept;      //!< the kept cluster
};

//! Why no box could be made, in words that name the cause ("no pixel of the mask has depth").
struct Failure {
  std::string message;
};

//! The object under `mask` in a frame seen by `camera`. `depth` and `mask` (and `rgb`, when not
//! null) are at the camera's resolution (the caller checks it); depth 0 means not measured.
//! `steps`, when not null, receives the intermediate clouds.
std::variant<Object, Failure> perceive(const Camera& camera, const DepthGrid& depth,
                                       const RgbImage* rgb, const Mask& mask,
                                       const Settings& settings, Steps* steps = nullptr);

//! The perception module's entry (ingest loads the module by name and calls through this).
struct Module {
  decltype(&perceive) perceive_object = nullptr;
};

}  // namespace lost3dsg::perception
