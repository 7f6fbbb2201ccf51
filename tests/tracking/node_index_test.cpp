// engine/tracking/node_index.h: candidates by place, label and description, kept right as nodes
// move.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <stdexcept>

#include "engine/tracking/node_index.h"

namespace lost3dsg {
namespace {

using ::testing::Contains;
using ::testing::Not;
using ::testing::UnorderedElementsAre;

Box box_at(double x, double y, double z) {
  return {Eigen::Vector3d(x, y, z) - Eigen::Vector3d::Constant(0.05),
          Eigen::Vector3d(x, y, z) + Eigen::Vector3d::Constant(0.05)};
}

TEST(NodeIndexTest, NearFindsWhatIsCloseAndFollowsAMove) {
  NodeIndex index;
  index.place(0, box_at(0.2, 0.2, 0.5), "mug", {});
  index.place(1, box_at(0.9, 0.1, 0.5), "book", {});  // another cell, 0.7 m away
  index.place(2, box_at(25, 3, 0.5), "mug", {});
  EXPECT_THAT(index.near({0.2, 0.2, 0.5}, 0.8), UnorderedElementsAre(0, 1));
  EXPECT_THAT(index.near({0.2, 0.2, 0.5}, 0.8), Not(Contains(2)));
  index.place(2, box_at(0.3, 0.3, 0.5), "mug", {});  // moved next to the others
  EXPECT_THAT(index.near({0.2, 0.2, 0.5}, 0.8), UnorderedElementsAre(0, 1, 2));
  EXPECT_THAT(index.near({25, 3, 0.5}, 0.8), Not(Contains(2)));
  EXPECT_THAT(index.near({-0.9, -0.9, 0.5}, 0.2), Not(Contains(0))) << "negative cells too";
  // A radius grown with a 10 km box touches 10^12 cells: the filled cells answer instead.
  EXPECT_THAT(index.near({0, 0, 0}, 1e4), UnorderedElementsAre(0, 1, 2));
}

TEST(NodeIndexTest, LabelsFollowRelabelling) {
  NodeIndex index;
  index.place(0, box_at(0, 0, 0), "mug", {});
  index.place(0, box_at(0, 0, 0), "cup", {});
  EXPECT_EQ(index.by_label().count("mug"), 0u);
  EXPECT_THAT(index.by_label().at("cup"), UnorderedElementsAre(0));
}

TEST(NodeIndexTest, DescribedLikeFindsExactlyTheCosinesAboveTheBound) {
  NodeIndex index;
  const std::vector<float> x = {1, 0, 0}, xy = {0.6f, 0.8f, 0}, z = {0, 0, 1};
  index.place(0, box_at(0, 0, 0), "a", x);
  index.place(1, box_at(5, 0, 0), "b", xy);
  index.place(2, box_at(9, 0, 0), "c", z);
  index.place(3, box_at(9, 9, 0), "d", {});
  EXPECT_THAT(index.described_like(x, 0.5f), UnorderedElementsAre(0, 1));
  EXPECT_THAT(index.described_like(x, 0.7f), UnorderedElementsAre(0));
  EXPECT_THAT(index.undescribed(), UnorderedElementsAre(3));
  index.place(1, box_at(5, 0, 0), "b", z);  // its description changed
  EXPECT_THAT(index.described_like(z, 0.9f), UnorderedElementsAre(1, 2));
  index.place(2, box_at(9, 0, 0), "c", {});  // lost it
  EXPECT_THAT(index.described_like(z, 0.9f), UnorderedElementsAre(1));
  EXPECT_THAT(index.undescribed(), UnorderedElementsAre(2, 3));
  EXPECT_TRUE(index.described_like(std::vector<float>{1, 0}, 0.0f).empty()) << "other dimension";
  EXPECT_THROW(index.place(4, box_at(0, 0, 0), "e", std::vector<float>{1, 0}),
               std::invalid_argument);
}

}  // namespace
}  // namespace lost3dsg
