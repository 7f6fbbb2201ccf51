#include "engine/tracking/assignment.h"

#include <algorithm>
#include <limits>

namespace lost3dsg {

namespace {

using Utility = std::vector<std::vector<std::optional<double>>>;

// The Hungarian method on a dense matrix: O(rows^2 x max(rows, columns)), so the caller puts the
// smaller side in the rows.
std::vector<std::optional<std::size_t>> assign_dense(const Utility& utility) {
  const std::size_t rows = utility.size();
  const std::size_t columns = rows == 0 ? 0 : utility[0].size();
  std::vector<std::optional<std::size_t>> result(rows);
  if (rows == 0 || columns == 0) return result;
  // Minimise cost with every row assigned, on at least as many columns as rows: allowed cells
  // cost (max - utility); forbidden cells and padding columns cost max, as a pair of utility 0
  // would: choosing one means leaving the row unpaired.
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

// The rows and columns joined by allowed cells, found by union-find over rows then columns.
struct Component {
  std::vector<std::size_t> rows, columns;
};

std::vector<Component> components_of(const Utility& utility, std::size_t columns) {
  const std::size_t rows = utility.size();
  std::vector<std::size_t> parent(rows + columns);
  for (std::size_t i = 0; i < parent.size(); ++i) parent[i] = i;
  const auto root = [&](std::size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  std::vector<bool> paired_somewhere(rows + columns, false);
  for (std::size_t r = 0; r < rows; ++r) {
    for (std::size_t c = 0; c < columns; ++c) {
      if (!utility[r][c]) continue;
      paired_somewhere[r] = paired_somewhere[rows + c] = true;
      parent[root(r)] = root(rows + c);
    }
  }
  std::vector<Component> components;
  std::vector<std::size_t> component_of(rows + columns, static_cast<std::size_t>(-1));
  for (std::size_t i = 0; i < rows + columns; ++i) {
    if (!paired_somewhere[i]) continue;
    std::size_t& index = component_of[root(i)];
    if (index == static_cast<std::size_t>(-1)) {
      index = components.size();
      components.emplace_back();
    }
    if (i < rows) {
      components[index].rows.push_back(i);
    } else {
      components[index].columns.push_back(i - rows);
    }
  }
  return components;
}

}  // namespace

std::vector<std::optional<std::size_t>> assign_one_to_one(const Utility& utility) {
  const std::size_t rows = utility.size();
  const std::size_t columns = rows == 0 ? 0 : utility[0].size();
  std::vector<std::optional<std::size_t>> result(rows);
  // Pairs of one component never compete with those of another: each is solved alone, its
  // smaller side as the rows (1,000 detections at one spot against 3 nodes cost 3^2 x 1,000).
  for (const Component& component : components_of(utility, columns)) {
    const bool transposed = component.rows.size() > component.columns.size();
    const std::vector<std::size_t>& side_rows = transposed ? component.columns : component.rows;
    const std::vector<std::size_t>& side_columns = transposed ? component.rows : component.columns;
    Utility part(side_rows.size(), std::vector<std::optional<double>>(side_columns.size()));
    for (std::size_t i = 0; i < side_rows.size(); ++i) {
      for (std::size_t j = 0; j < side_columns.size(); ++j) {
        part[i][j] = transposed ? utility[side_columns[j]][side_rows[i]]
                                : utility[side_rows[i]][side_columns[j]];
      }
    }
    const std::vector<std::optional<std::size_t>> paired = assign_dense(part);
    for (std::size_t i = 0; i < paired.size(); ++i) {
      if (!paired[i]) continue;
      if (transposed) {
        result[side_columns[*paired[i]]] = side_rows[i];
      } else {
        result[side_rows[i]] = side_columns[*paired[i]];
      }
    }
  }
  return result;
}

}  // namespace lost3dsg
