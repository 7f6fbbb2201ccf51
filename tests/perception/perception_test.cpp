// The perception room: back-projection on frames whose true boxes are known, the cluster step on
// a bleeding mask, colour from pixels, and the failures.
#include "engine/perception/perception.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace lost3dsg::perception {
namespace {

// A camera 1.5 m in front of a table, 1.2 m up, looking along +y and 30 degrees down.
Camera table_camera() {
  Camera camera;
  const double down = 30 * std::numbers::pi / 180;
  Eigen::Matrix3d world_R_camera;
  world_R_camera.col(0) = Eigen::Vector3d(1, 0, 0);
  world_R_camera.col(2) = Eigen::Vector3d(0, std::cos(down), -std::sin(down));
  world_R_camera.col(1) = world_R_camera.col(2).cross(world_R_camera.col(0));
  camera.world_T_camera = Eigen::Translation3d(0, -1.5, 1.2) * Eigen::Quaterniond(world_R_camera);
  return camera;
}

const Box kTable{{-0.5, -0.5, 0}, {0.5, 0.5, 0.75}};
const Box kWall{{-3, 1.0, 0}, {3, 1.1, 3}};
const Box kMug{{-0.05, -0.06, 0.75}, {0.05, 0.04, 0.87}};

// A frame of boxes seen by `camera`: the depth of the nearest box under each pixel, and which.
struct Rendered {
  DepthGrid depth;
  std::vector<int> hit;  // index into the boxes, -1 for none
};

Rendered render(const Camera& camera, const std::vector<Box>& boxes) {
  const Intrinsics& k = camera.intrinsics;
  Rendered frame{{k.height, k.width, std::vector<float>(std::size_t(k.width) * k.height, 0.0f)},
                 std::vector<int>(std::size_t(k.width) * k.height, -1)};
  const Eigen::Vector3d origin = camera.world_T_camera.translation();
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      const Eigen::Vector3d ray = ray_through(camera, u, v);
      double nearest = std::numeric_limits<double>::infinity();
      for (std::size_t i = 0; i < boxes.size(); ++i) {
        const auto crossing = ray_crossing(origin, ray, boxes[i]);
        if (crossing && crossing->first < nearest) {
          nearest = crossing->first;
          frame.hit[std::size_t(v) * k.width + u] = static_cast<int>(i);
        }
      }
      if (std::isfinite(nearest)) frame.depth.data[std::size_t(v) * k.width + u] = float(nearest);
    }
  }
  return frame;
}

Mask mask_of(const Rendered& frame, int index, int bleed_pixels = 0) {
  Mask mask{frame.depth.rows, frame.depth.cols, {}};
  mask.pixels.resize(frame.hit.size());
  for (std::size_t i = 0; i < frame.hit.size(); ++i) mask.pixels[i] = frame.hit[i] == index;
  for (int grow = 0; grow < bleed_pixels; ++grow) {  // a 3 x 3 dilation each time
    Mask wider = mask;
    for (int v = 0; v < mask.rows; ++v) {
      for (int u = 0; u < mask.cols; ++u) {
        for (int dv = -1; dv <= 1; ++dv) {
          for (int du = -1; du <= 1; ++du) {
            const int vv = v + dv, uu = u + du;
            if (vv >= 0 && vv < mask.rows && uu >= 0 && uu < mask.cols &&
                mask.pixels[std::size_t(vv) * mask.cols + uu]) {
              wider.pixels[std::size_t(v) * mask.cols + u] = 1;
            }
          }
        }
      }
    }
    mask = wider;
  }
  return mask;
}

double worst_corner_error(const Box& found, const Box& truth) {
  return std::max((found.min - truth.min).cwiseAbs().maxCoeff(),
                  (found.max - truth.max).cwiseAbs().maxCoeff());
}

Object perceived(const std::variant<Object, Failure>& result) {
  if (const auto* failure = std::get_if<Failure>(&result)) {
    ADD_FAILURE() << failure->message;
    return {};
  }
  return std::get<Object>(result);
}

TEST(Perception, AnExactMaskGivesTheTrueBoxOfAnObjectSeenFromAboveAndInFront) {
  const Camera camera = table_camera();
  const Rendered frame = render(camera, {kTable, kWall, kMug});
  Steps steps;
  const Object mug =
      perceived(perceive(camera, frame.depth, nullptr, mask_of(frame, 2), {}, &steps));
  // The top and the front face are seen: every corner within 1 cm (the eroded edge and the
  // pixel pitch, about 3 mm at 1.7 m).
  EXPECT_LT(worst_corner_error(mug.box, kMug), 0.01)
      << mug.box.min.transpose() << " / " << mug.box.max.transpose();
  EXPECT_GT(mug.points, 500);
  EXPECT_EQ(mug.kept_points, static_cast<int>(steps.kept.size()));
  EXPECT_LT(steps.filtered.size(), steps.masked.size());  // the voxel grid thinned the cloud
  EXPECT_FALSE(mug.rgb.has_value());                      // no colour image
  // The oriented box of an axis-aligned box lies along the axes, as large as the box.
  EXPECT_NEAR(mug.oriented.center.x(), kMug.center().x(), 0.01);
  EXPECT_NEAR(mug.oriented.size.prod(), mug.box.volume(), 0.3 * mug.box.volume());
}

TEST(Perception, AMaskThatBleedsOntoTheTableAndTheWallKeepsTheClusterAtItsCentre) {
  const Camera camera = table_camera();
  const Rendered frame = render(camera, {kTable, kWall, kMug});
  const Mask bleeding = mask_of(frame, 2, 6);
  Settings no_clusters;
  no_clusters.cluster_gap = 10;  // one cluster: what the box is without the cluster step
  const Object unclustered =
      perceived(perceive(camera, frame.depth, nullptr, bleeding, no_clusters));
  const Object mug = perceived(perceive(camera, frame.depth, nullptr, bleeding, {}));
  // The mask reaches the wall above the mug and the table around its foot. In one cluster they
  // make the box decimetres too large; left out, every corner is within 3 cm.
  EXPECT_GT(worst_corner_error(unclustered.box, kMug), 0.05);
  EXPECT_LT(worst_corner_error(mug.box, kMug), 0.03)
      << mug.box.min.transpose() << " / " << mug.box.max.transpose();
  EXPECT_LT(mug.kept_points, unclustered.kept_points);
}

TEST(Perception, TheColourIsTheDominantColourUnderTheMask) {
  const Camera camera = table_camera();
  const Rendered frame = render(camera, {kTable, kWall, kMug});
  RgbImage rgb{frame.depth.rows, frame.depth.cols, {}};
  for (const int hit : frame.hit) {
    const std::array<std::uint8_t, 3> colour = hit == 2 ? std::array<std::uint8_t, 3>{200, 30, 30}
                                                        : std::array<std::uint8_t, 3>{90, 90, 90};
    rgb.samples.insert(rgb.samples.end(), colour.begin(), colour.end());
  }
  const Object mug = perceived(perceive(camera, frame.depth, &rgb, mask_of(frame, 2, 4), {}));
  ASSERT_TRUE(mug.rgb.has_value());
  EXPECT_NEAR(mug.rgb->x(), 200 / 255.0, 0.02);
  EXPECT_NEAR(mug.rgb->y(), 30 / 255.0, 0.02);
  EXPECT_NEAR(mug.rgb->z(), 30 / 255.0, 0.02);
}

TEST(Perception, MasksWithoutPixelsOrDepthAreFailuresThatSayWhy) {
  const Camera camera = table_camera();
  const Rendered frame = render(camera, {kTable, kWall, kMug});
  Mask empty{frame.depth.rows, frame.depth.cols, std::vector<std::uint8_t>(frame.hit.size(), 0)};
  const auto none = perceive(camera, frame.depth, nullptr, empty, {});
  ASSERT_TRUE(std::holds_alternative<Failure>(none));
  EXPECT_EQ(std::get<Failure>(none).message, "the mask has no pixel on");

  DepthGrid unmeasured = frame.depth;
  std::fill(unmeasured.data.begin(), unmeasured.data.end(), 0.0f);
  const auto dark = perceive(camera, unmeasured, nullptr, mask_of(frame, 2), {});
  ASSERT_TRUE(std::holds_alternative<Failure>(dark));
  EXPECT_NE(std::get<Failure>(dark).message.find("only 0 of the mask's"), std::string::npos)
      << std::get<Failure>(dark).message;
}

TEST(Perception, AMaskThatErosionThinsToTooFewPointsIsKeptWhole) {
  const Camera camera = table_camera();
  const Rendered frame = render(camera, {kTable, kWall, kMug});
  Mask sliver = mask_of(frame, 2);
  // Six columns of the mug's pixels: two rows survive erosion by 2, with fewer than 50 points.
  int first = sliver.cols;
  for (std::size_t i = 0; i < sliver.pixels.size(); ++i) {
    if (sliver.pixels[i]) first = std::min(first, static_cast<int>(i % sliver.cols));
  }
  for (std::size_t i = 0; i < sliver.pixels.size(); ++i) {
    const int u = static_cast<int>(i % sliver.cols);
    if (u < first + 20 || u >= first + 26) sliver.pixels[i] = 0;
  }
  Settings many;
  many.min_points = 150;  // more than erosion leaves, fewer than the sliver has
  const Object mug = perceived(perceive(camera, frame.depth, nullptr, sliver, many));
  EXPECT_GE(mug.points, 150);
}

TEST(Perception, AMaskOfOnePixelIsKeptWholeRatherThanErodedAway) {
  const Camera camera = table_camera();
  const Rendered frame = render(camera, {kTable, kWall, kMug});
  Mask thin = mask_of(frame, 2);
  // Keep one row of the mug's pixels: erosion would empty it.
  bool kept_row = false;
  for (int v = 0; v < thin.rows; ++v) {
    bool any = false;
    for (int u = 0; u < thin.cols; ++u) any = any || thin.pixels[std::size_t(v) * thin.cols + u];
    if (any && !kept_row) {
      kept_row = true;
      continue;
    }
    std::fill_n(thin.pixels.begin() + std::ptrdiff_t(v) * thin.cols, thin.cols, 0);
  }
  const Object mug = perceived(perceive(camera, frame.depth, nullptr, thin, {}));
  EXPECT_GT(mug.mask_pixels, 5);
  EXPECT_LT(worst_corner_error(mug.box, kMug), 0.15);
}

}  // namespace
}  // namespace lost3dsg::perception
