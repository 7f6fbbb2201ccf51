// Visibility by frustum, range and occlusion, and the ray-cast depth grid.
#include <gtest/gtest.h>

#include "eval/sim_visibility.h"

namespace lost3dsg::sim {
namespace {

Box box(Eigen::Vector3d centre, double half) {
  return Box{centre - Eigen::Vector3d::Constant(half), centre + Eigen::Vector3d::Constant(half)};
}

World room() {
  World world;
  world.rooms.push_back({"room", Box{{0, 0, 0}, {10, 6, 3}}});
  return world;
}

int add(World& world, const Box& b) {
  Entity e;
  e.id = "thing-" + std::to_string(world.entities.size() + 1);
  e.box = b;
  e.present = true;
  world.entities.push_back(e);
  return static_cast<int>(world.entities.size()) - 1;
}

// A camera at (1, 3, 1.5) looking along +x.
Camera camera() { return look_at({1, 3, 1.5}, {5, 3, 1.5}, Intrinsics{}, 0.3, 4.0); }

TEST(LookAt, OpticalFrameAxes) {
  const Camera c = camera();
  const Eigen::Matrix3d r = c.world_T_camera.linear();
  EXPECT_TRUE(r.col(2).isApprox(Eigen::Vector3d::UnitX()));   // z forward
  EXPECT_TRUE(r.col(0).isApprox(-Eigen::Vector3d::UnitY()));  // x right (world -y)
  EXPECT_TRUE(r.col(1).isApprox(-Eigen::Vector3d::UnitZ()));  // y down
  const auto pixel = project(c, {3, 3, 1.5});
  ASSERT_TRUE(pixel);
  EXPECT_NEAR((*pixel)[0], 319.5, 1e-9);
  EXPECT_NEAR((*pixel)[2], 2.0, 1e-12);
  // A point to the world's -y (the camera's right) lands right of the centre.
  EXPECT_GT((*project(c, {3, 2.5, 1.5}))[0], 319.5);
}

TEST(Visibility, FrustumAndRange) {
  World world = room();
  const int ahead = add(world, box({3, 3, 1.5}, 0.1));
  const int behind = add(world, box({0.5, 3, 1.5}, 0.1));
  const int far = add(world, box({6, 3, 1.5}, 0.1));
  const int aside = add(world, box({1.5, 5.5, 1.5}, 0.1));
  EXPECT_DOUBLE_EQ(visible_fraction(world, camera(), world.entities[ahead].box, ahead), 1.0);
  EXPECT_DOUBLE_EQ(visible_fraction(world, camera(), world.entities[behind].box, behind), 0.0);
  EXPECT_DOUBLE_EQ(visible_fraction(world, camera(), world.entities[far].box, far), 0.0);
  EXPECT_DOUBLE_EQ(visible_fraction(world, camera(), world.entities[aside].box, aside), 0.0);
}

TEST(Visibility, NearerBoxesOcclude) {
  World world = room();
  const int target = add(world, box({3.5, 3, 1.5}, 0.1));
  const int wall = add(world, box({2.5, 3, 1.5}, 0.4));
  EXPECT_DOUBLE_EQ(visible_fraction(world, camera(), world.entities[target].box, target), 0.0);
  world.entities[wall].present = false;  // a removed object hides nothing
  EXPECT_DOUBLE_EQ(visible_fraction(world, camera(), world.entities[target].box, target), 1.0);
  world.walls.push_back(box({2.5, 3, 1.5}, 0.4));  // walls too
  EXPECT_DOUBLE_EQ(visible_fraction(world, camera(), world.entities[target].box, target), 0.0);
}

TEST(Visibility, PartialOcclusionGivesAFraction) {
  World world = room();
  const int target = add(world, Box{{3.4, 2.7, 1.4}, {3.6, 3.3, 1.6}});
  add(world, Box{{2.4, 2.95, 1.0}, {2.6, 4.0, 2.0}});  // hides the target's +y half
  const double seen = visible_fraction(world, camera(), world.entities[target].box, target);
  EXPECT_GT(seen, 0.2);
  EXPECT_LT(seen, 0.8);
}

TEST(DepthGrid, FacingAWallReadsItsDistanceEverywhere) {
  const World world = room();
  const Camera c = look_at({1, 3, 1.5}, {10, 3, 1.5}, Intrinsics{}, 0.3, 4.0);
  const DepthGrid grid = render_depth(world, c, 32, 24, 20.0);
  ASSERT_EQ(grid.data.size(), 32u * 24u);
  // Depth is along the optical axis: a wall facing the camera at 9 m reads 9 in every cell
  // that sees it (corner cells may see the floor or ceiling first, which are nearer).
  EXPECT_NEAR(grid.data[12 * 32 + 16], 9.0, 1e-5);
  for (float cell : grid.data) EXPECT_LE(cell, 9.0 + 1e-5);
}

TEST(DepthGrid, BoxesAreNearerAndFarCellsReadZero) {
  World world = room();
  add(world, box({3, 3, 1.5}, 0.3));
  const Camera c = look_at({1, 3, 1.5}, {10, 3, 1.5}, Intrinsics{}, 0.3, 4.0);
  const DepthGrid grid = render_depth(world, c, 32, 24, 5.0);
  EXPECT_NEAR(grid.data[12 * 32 + 16], 1.7, 1e-5);  // the box's near face
  EXPECT_EQ(grid.data[12 * 32 + 4], 0.0f);          // the side wall at 6.9 m is beyond 5 m
}

TEST(PlaceInView, UsesTheFrameAlone) {
  World world = room();
  const Camera c = camera();
  const Box place = box({3.5, 3, 1.5}, 0.1);
  EXPECT_TRUE(place_in_view(c, nullptr, place));
  EXPECT_FALSE(place_in_view(c, nullptr, box({0.5, 3, 1.5}, 0.1)));
  add(world, box({2.5, 3, 1.5}, 0.4));
  const DepthGrid occluded = render_depth(world, c, 32, 24, 6.0);
  EXPECT_FALSE(place_in_view(c, &occluded, place));
  const DepthGrid clear = render_depth(room(), c, 32, 24, 6.0);
  EXPECT_TRUE(place_in_view(c, &clear, place));
}

TEST(FillInViewSeqs, OnlyUntilTheObjectsNextEvent) {
  Truth truth;
  truth.objects.push_back({"cup-1", "cup", false, "", "", ""});
  const Box a = box({3.5, 3, 1.5}, 0.1), b = box({3.5, 3.5, 1.5}, 0.1);
  truth.events.push_back(
      {0, EventKind::kPlace, "cup-1", a, std::nullopt, std::nullopt, std::nullopt, std::nullopt});
  truth.events.push_back(
      {2, EventKind::kMove, "cup-1", b, std::nullopt, std::nullopt, std::nullopt, std::nullopt});
  std::vector<FrameView> frames;
  for (std::int64_t seq = 0; seq < 4; ++seq) frames.push_back({seq, camera(), std::nullopt});
  frames[3].camera.reset();
  fill_in_view_seqs(truth, frames);
  EXPECT_EQ(*truth.events[0].in_view_seqs, (std::vector<std::int64_t>{0, 1}));
  EXPECT_EQ(*truth.events[1].in_view_seqs, (std::vector<std::int64_t>{2}));
}

}  // namespace
}  // namespace lost3dsg::sim
