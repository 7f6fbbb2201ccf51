// engine/tracking/assignment.h: the one-to-one assignment is optimal, respects forbidden cells and
// works for any shape (few detections and many candidate nodes, or the reverse).
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>

#include "engine/tracking/assignment.h"

namespace lost3dsg {
namespace {

using Utility = std::vector<std::vector<std::optional<double>>>;

double total(const Utility& utility, const std::vector<std::optional<std::size_t>>& pairs) {
  double sum = 0;
  for (std::size_t r = 0; r < pairs.size(); ++r) {
    if (pairs[r]) sum += *utility[r][*pairs[r]];
  }
  return sum;
}

// The best total by trying every injective map of rows to columns or "unpaired".
double brute_force(const Utility& utility, std::size_t row, std::vector<bool>& used) {
  if (row == utility.size()) return 0;
  double best = brute_force(utility, row + 1, used);  // row unpaired
  for (std::size_t c = 0; c < utility[row].size(); ++c) {
    if (used[c] || !utility[row][c]) continue;
    used[c] = true;
    best = std::max(best, *utility[row][c] + brute_force(utility, row + 1, used));
    used[c] = false;
  }
  return best;
}

TEST(AssignmentTest, TwoRowsWantingOneColumnShareFairly) {
  // Row 0 likes column 0 a bit more, row 1 can only take column 0: the total decides.
  const Utility utility = {{2.0, 1.9}, {1.5, std::nullopt}};
  const auto pairs = assign_one_to_one(utility);
  EXPECT_EQ(pairs[0], 1u);
  EXPECT_EQ(pairs[1], 0u);
}

TEST(AssignmentTest, ForbiddenCellsAreNeverPaired) {
  const Utility utility = {{std::nullopt, std::nullopt}, {1.0, std::nullopt}, {2.0, std::nullopt}};
  const auto pairs = assign_one_to_one(utility);
  EXPECT_FALSE(pairs[0]);
  EXPECT_FALSE(pairs[1]);
  EXPECT_EQ(pairs[2], 0u);
}

// Dense matrices, and sparse ones whose allowed cells fall apart into components, some with more
// rows than columns (solved transposed).
TEST(AssignmentTest, OptimalOnRandomMatricesOfEveryShape) {
  std::mt19937 random(7);
  std::uniform_real_distribution<double> gain(0.1, 3.0);
  for (double density : {0.6, 0.2}) {
    std::bernoulli_distribution allowed(density);
    for (int trial = 0; trial < 300; ++trial) {
      const std::size_t rows = 1 + trial % 6, columns = 1 + (trial / 6) % 6;
      Utility utility(rows, std::vector<std::optional<double>>(columns));
      for (auto& row : utility) {
        for (auto& cell : row) {
          if (allowed(random)) cell = gain(random);
        }
      }
      const auto pairs = assign_one_to_one(utility);
      std::vector<bool> taken(columns, false);
      for (std::size_t r = 0; r < rows; ++r) {
        if (!pairs[r]) continue;
        ASSERT_TRUE(utility[r][*pairs[r]]) << "trial " << trial;
        ASSERT_FALSE(taken[*pairs[r]]) << "column used twice, trial " << trial;
        taken[*pairs[r]] = true;
      }
      std::vector<bool> used(columns, false);
      EXPECT_NEAR(total(utility, pairs), brute_force(utility, 0, used), 1e-9)
          << "density " << density << ", trial " << trial;
    }
  }
}

// 2,000 detections at one spot against 3 nodes (a hostile frame) pair the 3 best: each node with
// the row that values it most, when the three differ.
TEST(AssignmentTest, ManyRowsAgainstFewColumnsPairTheBest) {
  Utility utility(2000, std::vector<std::optional<double>>(3));
  for (std::size_t r = 0; r < utility.size(); ++r) {
    for (std::size_t c = 0; c < 3; ++c) utility[r][c] = 1.0 + 0.0001 * double((r * (c + 1)) % 997);
  }
  utility[10][0] = 5.0, utility[20][1] = 5.0, utility[30][2] = 5.0;
  const auto pairs = assign_one_to_one(utility);
  EXPECT_EQ(pairs[10], 0u);
  EXPECT_EQ(pairs[20], 1u);
  EXPECT_EQ(pairs[30], 2u);
  EXPECT_EQ(std::count_if(pairs.begin(), pairs.end(), [](const auto& p) { return p.has_value(); }),
            3);
}

}  // namespace
}  // namespace lost3dsg
