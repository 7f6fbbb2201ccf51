#include "engine/tracking/assignment.h"

#include <algorithm>
#include <limits>

namespace lost3dsg {

std::vector<std::optional<std::size_t>> assign_one_to_one(
    const std::vector<std::vector<std::optional<double>>>& utility) {
  const std::size_t rows = utility.size();
  const std::size_t columns = rows == 0 ? 0 : utility[0].size();
  std::vector<std::optional<std::size_t>> result(rows);
  if (rows == 0 || columns == 0) return result;
  // Minimise cost with every row assigned, on at least as many columns as rows: allowed cells
  // cost (max - utility); forbidden cells and padding columns cost max, as a pair of utility 0
  // would: choosing one means leaving the row unpaired. Rows are few (a frame's detections),
  // columns many (candidate nodes): O(rows^2 x columns), not O(columns^3).
  const std::size_t n = std::max(rows, columns);
  double max_utility = 0;
  for (const auto& row : utility) {
    for (const auto& cell : row) {
      if (cell) max_utility = std::max(max_utility, *cell);
    }
  }
  const double forbidden = max_utility;
  auto cost = [&](std::size_t r, std::size_t c) {
    if (r >= rows || c >= columns || !utility[r][c]) return forbidden;
    return max_utility - *utility[r][c];
  };
  // The classic O(n^3) potentials formulation; indices are 1-based, 0 is the virtual column.
  const double infinity = std::numeric_limits<double>::infinity();
  std::vector<double> u(rows + 1, 0), v(n + 1, 0);
  std::vector<std::size_t> row_of(n + 1, 0), way(n + 1, 0);
  for (std::size_t r = 1; r <= rows; ++r) {
    row_of[0] = r;
    std::size_t column = 0;
    std::vector<double> slack(n + 1, infinity);
    std::vector<bool> used(n + 1, false);
    do {
      used[column] = true;
      const std::size_t row = row_of[column];
      double delta = infinity;
      std::size_t next = 0;
      for (std::size_t c = 1; c <= n; ++c) {
        if (used[c]) continue;
        const double reduced = cost(row - 1, c - 1) - u[row] - v[c];
        if (reduced < slack[c]) {
          slack[c] = reduced;
          way[c] = column;
        }
        if (slack[c] < delta) {
          delta = slack[c];
          next = c;
        }
      }
      for (std::size_t c = 0; c <= n; ++c) {
        if (used[c]) {
          u[row_of[c]] += delta;
          v[c] -= delta;
        } else {
          slack[c] -= delta;
        }
      }
      column = next;
    } while (row_of[column] != 0);
    do {
      const std::size_t previous = way[column];
      row_of[column] = row_of[previous];
      column = previous;
    } while (column != 0);
  }
  for (std::size_t c = 1; c <= n; ++c) {
    if (row_of[c] == 0) continue;  // a column no row took
    const std::size_t r = row_of[c] - 1;
    if (c - 1 < columns && utility[r][c - 1]) result[r] = c - 1;
  }
  return result;
}

}  // namespace lost3dsg
