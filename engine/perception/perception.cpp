#include "engine/perception/perception.h"

#include <pcl/common/common.h>
#include <pcl/features/moment_of_inertia_estimation.h>
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <unordered_set>

namespace lost3dsg::perception {

namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

// The mask's pixels within their bounding rectangle, eroded by `pixels` (a 3 x 3 cross each
// time). A mask that erosion would empty is kept whole: a thin or distant object is all edge
// (so is one that erosion leaves with fewer than min_points pixels with depth; perceive()).
struct MaskRegion {
  cv::Rect rect;   // in the image
  cv::Mat whole;   // CV_8U, rect's size, 255 where the mask is
  cv::Mat on;      // ... where the eroded mask is
  int pixels = 0;  // of the eroded mask
};

std::optional<MaskRegion> eroded_region(const Mask& mask, int pixels) {
  const cv::Mat full(mask.rows, mask.cols, CV_8U, const_cast<std::uint8_t*>(mask.pixels.data()));
  std::vector<cv::Point> on;
  cv::findNonZero(full, on);
  if (on.empty()) return std::nullopt;
  MaskRegion region;
  region.rect = cv::boundingRect(on);
  cv::compare(full(region.rect), 0, region.whole, cv::CMP_NE);
  region.on = region.whole;
  if (pixels > 0) {
    cv::Mat eroded;
    cv::erode(region.whole, eroded, cv::getStructuringElement(cv::MORPH_CROSS, {3, 3}), {-1, -1},
              pixels, cv::BORDER_CONSTANT, 0);
    if (cv::countNonZero(eroded) > 0) region.on = eroded;
  }
  region.pixels = cv::countNonZero(region.on);
  return region;
}

// The world points of the pixels of `on` (a mask over region.rect) that have depth.
Cloud::Ptr back_project(const Camera& camera, const DepthGrid& depth, const MaskRegion& region,
                        const cv::Mat& on_pixels) {
  auto cloud = std::make_shared<Cloud>();
  const Intrinsics& k = camera.intrinsics;
  const Eigen::Isometry3f world_T_camera = camera.world_T_camera.cast<float>();
  for (int r = 0; r < region.rect.height; ++r) {
    const std::uint8_t* on = on_pixels.ptr<std::uint8_t>(r);
    const int v = region.rect.y + r;
    for (int c = 0; c < region.rect.width; ++c) {
      if (on[c] == 0) continue;
      const int u = region.rect.x + c;
      const float d = depth.data[static_cast<std::size_t>(v) * depth.cols + u];
      if (!(d > 0)) continue;
      const Eigen::Vector3f camera_P(static_cast<float>((u - k.cx) / k.fx) * d,
                                     static_cast<float>((v - k.cy) / k.fy) * d, d);
      const Eigen::Vector3f world_P = world_T_camera * camera_P;
      cloud->push_back(pcl::PointXYZ(world_P.x(), world_P.y(), world_P.z()));
    }
  }
  return cloud;
}

// The centre in pixels of the pixels of `on` (a mask over region.rect, not empty).
Eigen::Vector2d centre_of(const MaskRegion& region, const cv::Mat& on) {
  const cv::Moments moments = cv::moments(on, true);
  return {region.rect.x + moments.m10 / moments.m00, region.rect.y + moments.m01 / moments.m00};
}

// The centroids of the cloud's points in each voxel of a grid of `leaf` (aligned at the origin).
Cloud::Ptr voxel_grid(const Cloud::Ptr& cloud, float leaf) {
  auto voxels = std::make_shared<Cloud>();
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setInputCloud(cloud);
  grid.setLeafSize(leaf, leaf, leaf);
  grid.filter(*voxels);
  return voxels;
}

// The key of the voxel of `leaf` (the voxel grid's: the floor of each coordinate over the leaf)
// that holds `point`: 21 bits an axis, which a cloud of a camera's range never exceeds.
std::int64_t voxel_key(const pcl::PointXYZ& point, float inverse_leaf) {
  const auto axis = [&](float x) {
    return (static_cast<std::int64_t>(std::floor(x * inverse_leaf)) + (1 << 20)) & 0x1fffff;
  };
  return (axis(point.x) << 42) | (axis(point.y) << 21) | axis(point.z);
}

Cloud::Ptr voxel_and_outlier_filtered(const Cloud::Ptr& cloud, const Settings& settings) {
  Cloud::Ptr voxels = voxel_grid(cloud, static_cast<float>(settings.voxel_size));
  if (static_cast<int>(voxels->size()) <= settings.outlier_neighbours) return voxels;
  auto inliers = std::make_shared<Cloud>();
  pcl::StatisticalOutlierRemoval<pcl::PointXYZ> outliers;
  outliers.setInputCloud(voxels);
  outliers.setMeanK(settings.outlier_neighbours);
  outliers.setStddevMulThresh(settings.outlier_deviations);
  outliers.filter(*inliers);
  return inliers->empty() ? voxels : inliers;
}

// The cluster that covers the mask's centre: of the clusters of at least min_points points (any
// when none has), the one with a point whose pixel is nearest the centre. Background the mask
// bled onto lies at its rim, around the object, never under its centre.
std::vector<int> cluster_at_centre(const Cloud::Ptr& cloud, const Camera& camera,
                                   const Eigen::Vector2d& centre, const Settings& settings) {
  auto tree = std::make_shared<pcl::search::KdTree<pcl::PointXYZ>>();
  tree->setInputCloud(cloud);
  std::vector<pcl::PointIndices> clusters;
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> extraction;
  extraction.setClusterTolerance(settings.cluster_gap);
  extraction.setMinClusterSize(1);
  extraction.setMaxClusterSize(std::numeric_limits<pcl::uindex_t>::max());
  extraction.setSearchMethod(tree);
  extraction.setInputCloud(cloud);
  extraction.extract(clusters);
  const bool any_large = std::any_of(clusters.begin(), clusters.end(), [&](const auto& cluster) {
    return static_cast<int>(cluster.indices.size()) >= settings.min_points;
  });
  const Eigen::Isometry3d camera_T_world = camera.world_T_camera.inverse();
  double best = std::numeric_limits<double>::infinity();
  const pcl::PointIndices* chosen = nullptr;
  for (const pcl::PointIndices& cluster : clusters) {
    if (any_large && static_cast<int>(cluster.indices.size()) < settings.min_points) continue;
    for (const int index : cluster.indices) {
      const Eigen::Vector3d camera_P =
          camera_T_world * (*cloud)[index].getVector3fMap().cast<double>();
      if (camera_P.z() <= 0) continue;
      const double distance = (pixel_of(camera.intrinsics, camera_P) - centre).squaredNorm();
      if (distance < best) {
        best = distance;
        chosen = &cluster;
      }
    }
  }
  if (chosen == nullptr) return {};
  return {chosen->indices.begin(), chosen->indices.end()};
}

// The points of `whole` (the whole mask's) at or above `floor` that belong to `cluster`: those in
// a voxel whose centroid lies within the cluster gap of the cluster, grown twice, so that they
// reach an object's own edge that the eroded mask lost (2 pixels of a surface seen at a grazing
// angle are centimetres). They give the box, not the voxel centroids, which lie up to half a
// leaf inside the surface. Voxels, not points, are tested: a tenth of the queries.
Cloud::Ptr members(const Cloud::Ptr& whole, const Cloud::Ptr& cluster, float floor,
                   const Settings& settings) {
  auto standing = std::make_shared<Cloud>();
  for (const pcl::PointXYZ& point : *whole) {
    if (point.z >= floor) standing->push_back(point);
  }
  const auto leaf = static_cast<float>(settings.voxel_size);
  const Cloud::Ptr voxels = voxel_grid(standing, leaf);
  const auto gap = static_cast<float>(settings.cluster_gap * settings.cluster_gap);
  Cloud::Ptr grown = cluster;
  std::vector<int> nearest(1);
  std::vector<float> squared(1);
  for (int hop = 0; hop < 2; ++hop) {
    pcl::search::KdTree<pcl::PointXYZ> tree;
    tree.setInputCloud(grown);
    auto next = std::make_shared<Cloud>();
    for (const pcl::PointXYZ& voxel : *voxels) {
      if (tree.nearestKSearch(voxel, 1, nearest, squared) == 1 && squared[0] <= gap) {
        next->push_back(voxel);
      }
    }
    if (next->empty()) break;
    grown = next;
  }
  std::unordered_set<std::int64_t> kept;
  for (const pcl::PointXYZ& voxel : *grown) kept.insert(voxel_key(voxel, 1.0f / leaf));
  auto result = std::make_shared<Cloud>();
  for (const pcl::PointXYZ& point : *standing) {
    if (kept.count(voxel_key(point, 1.0f / leaf)) != 0) result->push_back(point);
  }
  return result;
}

// The points of `cloud` that `indices` name.
Cloud::Ptr subset(const Cloud::Ptr& cloud, const std::vector<int>& indices) {
  auto result = std::make_shared<Cloud>();
  for (const int index : indices) result->push_back((*cloud)[index]);
  return result;
}

OrientedBox oriented_box(const Cloud::Ptr& cloud) {
  pcl::MomentOfInertiaEstimation<pcl::PointXYZ> moments;
  moments.setInputCloud(cloud);
  moments.setAngleStep(90.0f);  // the eccentricity's sweep, which the box does not use
  moments.compute();
  pcl::PointXYZ min_point, max_point, position;
  Eigen::Matrix3f rotation;
  OrientedBox box;
  if (!moments.getOBB(min_point, max_point, position, rotation)) return box;
  box.center = position.getVector3fMap().cast<double>();
  box.world_R_box = rotation.cast<double>();
  box.size = (max_point.getVector3fMap() - min_point.getVector3fMap()).cast<double>();
  return box;
}

// The centre of the largest k-means cluster, in CIELAB, of the colour pixels under the region.
Eigen::Vector3d dominant_colour(const RgbImage& rgb, const MaskRegion& region, int clusters) {
  constexpr int kMaxSamples = 1024;  // every n-th pixel beyond this: the estimate needs no more
  const int stride = std::max(1, region.pixels / kMaxSamples);
  cv::Mat samples(0, 1, CV_32FC3);
  int seen = 0;
  for (int r = 0; r < region.rect.height; ++r) {
    const std::uint8_t* on = region.on.ptr<std::uint8_t>(r);
    for (int c = 0; c < region.rect.width; ++c) {
      if (on[c] == 0 || seen++ % stride != 0) continue;
      const std::size_t at =
          3 * (static_cast<std::size_t>(region.rect.y + r) * rgb.cols + region.rect.x + c);
      samples.push_back(cv::Vec3f(rgb.samples[at] / 255.0f, rgb.samples[at + 1] / 255.0f,
                                  rgb.samples[at + 2] / 255.0f));
    }
  }
  cv::Mat lab;
  cv::cvtColor(samples, lab, cv::COLOR_RGB2Lab);
  const int k = std::min(clusters, lab.rows);
  cv::Mat labels, centres;
  cv::theRNG().state = 0x4c4f5354;  // k-means++ seeding: the same pixels give the same colour
  cv::kmeans(lab.reshape(1, lab.rows), k, labels,
             cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 20, 0.5), 1,
             cv::KMEANS_PP_CENTERS, centres);
  std::vector<int> counts(static_cast<std::size_t>(k), 0);
  for (int i = 0; i < labels.rows; ++i) ++counts[static_cast<std::size_t>(labels.at<int>(i))];
  const int largest =
      static_cast<int>(std::max_element(counts.begin(), counts.end()) - counts.begin());
  cv::Mat centre_lab(1, 1, CV_32FC3, centres.ptr<float>(largest));
  cv::Mat centre_rgb;
  cv::cvtColor(centre_lab, centre_rgb, cv::COLOR_Lab2RGB);
  const cv::Vec3f value = centre_rgb.at<cv::Vec3f>(0, 0);
  return Eigen::Vector3d(value[0], value[1], value[2]).cwiseMax(0.0).cwiseMin(1.0);
}

std::vector<Eigen::Vector3f> points_of(const Cloud& cloud) {
  std::vector<Eigen::Vector3f> points;
  points.reserve(cloud.size());
  for (const pcl::PointXYZ& point : cloud) points.push_back(point.getVector3fMap());
  return points;
}

}  // namespace

std::variant<Object, Failure> perceive(const Camera& camera, const DepthGrid& depth,
                                       const RgbImage* rgb, const Mask& mask,
                                       const Settings& settings, Steps* steps) {
  std::optional<MaskRegion> region = eroded_region(mask, settings.erode_pixels);
  if (!region) return Failure{"the mask has no pixel on"};
  Object object;
  object.mask_pixels = region->pixels;
  // The eroded mask shares its pixels with the whole one when erosion was not applied.
  const Cloud::Ptr whole = back_project(camera, depth, *region, region->whole);
  Cloud::Ptr masked = region->on.data == region->whole.data
                          ? whole
                          : back_project(camera, depth, *region, region->on);
  if (static_cast<int>(masked->size()) < settings.min_points) {
    // A sliver that erosion thinned to too few points with depth: the whole mask, then.
    masked = whole;
    object.mask_pixels = region->pixels = cv::countNonZero(region->whole);
    region->on = region->whole;
  }
  const Eigen::Vector2d centre = centre_of(*region, region->on);
  object.points = static_cast<int>(masked->size());
  if (object.points < settings.min_points) {
    return Failure{"only " + std::to_string(object.points) + " of the mask's " +
                   std::to_string(region->pixels) + " pixels have depth, fewer than min_points (" +
                   std::to_string(settings.min_points) + ")"};
  }
  const Cloud::Ptr filtered = voxel_and_outlier_filtered(masked, settings);
  // The object's cluster reaches down to the surface it stands on, to which a mask that spilled
  // onto it joins the object: its lowest layer is left out and the rest clustered again.
  const Cloud::Ptr joined = subset(filtered, cluster_at_centre(filtered, camera, centre, settings));
  if (joined->empty()) return Failure{"no point of the mask lies in front of the camera"};
  pcl::PointXYZ low, high;
  pcl::getMinMax3D(*joined, low, high);
  auto floor = static_cast<float>(low.z + settings.support_layer);
  std::vector<int> upper;
  for (int i = 0; i < static_cast<int>(joined->size()); ++i) {
    if ((*joined)[i].z >= floor) upper.push_back(i);
  }
  Cloud::Ptr standing = joined;
  if (static_cast<int>(upper.size()) >= settings.min_points) {
    const Cloud::Ptr rest = subset(joined, upper);
    standing = subset(rest, cluster_at_centre(rest, camera, centre, settings));
  } else {  // a flat object: all foot
    floor = -std::numeric_limits<float>::infinity();
  }
  const Cloud::Ptr kept = members(whole, standing, floor, settings);
  if (kept->empty()) return Failure{"no cluster of the mask's points lies in front of the camera"};
  object.kept_points = static_cast<int>(kept->size());
  pcl::PointXYZ min_point, max_point;
  pcl::getMinMax3D(*kept, min_point, max_point);
  object.box = {min_point.getVector3fMap().cast<double>(),
                max_point.getVector3fMap().cast<double>()};
  // Standing on its lowest layer, it reaches down to the lowest point of the whole mask there.
  if (min_point.z <= floor + settings.cluster_gap) {
    object.box.min.z() = low.z;
    for (const pcl::PointXYZ& point : *whole) {
      if (point.z < object.box.min.z() && point.z >= low.z - settings.voxel_size &&
          point.x >= min_point.x && point.x <= max_point.x && point.y >= min_point.y &&
          point.y <= max_point.y) {
        object.box.min.z() = point.z;
      }
    }
  }
  object.oriented = oriented_box(kept);
  if (rgb != nullptr) object.rgb = dominant_colour(*rgb, *region, settings.colour_clusters);
  if (steps != nullptr) {
    steps->masked = points_of(*masked);
    steps->filtered = points_of(*filtered);
    steps->kept = points_of(*kept);
  }
  return object;
}

}  // namespace lost3dsg::perception
