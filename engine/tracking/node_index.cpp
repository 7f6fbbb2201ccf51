#include "engine/tracking/node_index.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace lost3dsg {

namespace {

constexpr std::size_t kNoNode = static_cast<std::size_t>(-1);   // a freed column
constexpr std::int64_t kBias = 1 << 20, kMask = (1 << 21) - 1;  // a cell key's axes (key())

void erase_value(std::vector<std::size_t>& values, std::size_t value) {
  auto it = std::find(values.begin(), values.end(), value);
  if (it == values.end()) return;
  *it = values.back();
  values.pop_back();
}

}  // namespace

// 21 bits per axis: +-1,048,576 cells, +-1,000 km at 1 m cells (the parser bounds every
// coordinate to 1e6 m), so a key gives its coordinates back.
std::int64_t NodeIndex::key(std::int64_t x, std::int64_t y, std::int64_t z) {
  return (((x + kBias) & kMask) << 42) | (((y + kBias) & kMask) << 21) | ((z + kBias) & kMask);
}

std::array<std::int64_t, 3> NodeIndex::coordinates(std::int64_t key) {
  return {((key >> 42) & kMask) - kBias, ((key >> 21) & kMask) - kBias, (key & kMask) - kBias};
}

std::int64_t NodeIndex::cell_of(const Eigen::Vector3d& point) const {
  return key(static_cast<std::int64_t>(std::floor(point.x() / cell_)),
             static_cast<std::int64_t>(std::floor(point.y() / cell_)),
             static_cast<std::int64_t>(std::floor(point.z() / cell_)));
}

void NodeIndex::place(std::size_t node, const Box& box, const std::string& label,
                      std::span<const float> description) {
  if (entries_.size() <= node) entries_.resize(node + 1);
  const std::int64_t cell = cell_of(box.center());
  max_diagonal_ = std::max(max_diagonal_, box.size().norm());
  std::optional<Entry>& entry = entries_[node];
  if (!entry || entry->cell != cell || entry->label != label) {
    std::optional<std::size_t> column = entry ? entry->column : std::nullopt;
    if (entry) {
      erase_value(cells_[entry->cell], node);
      erase_value(labels_[entry->label], node);
      if (labels_[entry->label].empty()) labels_.erase(entry->label);
    }
    entry = Entry{cell, label, column};
    cells_[cell].push_back(node);
    labels_[label].push_back(node);
  }
  if (description.empty()) {
    if (entry->column) {
      free_columns_.push_back(*entry->column);
      column_node_[*entry->column] = kNoNode;
      descriptions_.col(static_cast<Eigen::Index>(*entry->column)).setZero();
      entry->column.reset();
    }
    return;
  }
  const auto dimension = static_cast<Eigen::Index>(description.size());
  if (column_node_.empty() && free_columns_.empty()) descriptions_.resize(dimension, 0);
  if (dimension != descriptions_.rows()) {
    throw std::invalid_argument("node index: a description of dimension " +
                                std::to_string(dimension) + " among vectors of dimension " +
                                std::to_string(descriptions_.rows()));
  }
  if (!entry->column) {
    if (!free_columns_.empty()) {
      entry->column = free_columns_.back();
      free_columns_.pop_back();
      column_node_[*entry->column] = node;
    } else {
      entry->column = column_node_.size();
      column_node_.push_back(node);
      if (static_cast<Eigen::Index>(column_node_.size()) > descriptions_.cols()) {
        descriptions_.conservativeResize(dimension,
                                         std::max<Eigen::Index>(64, 2 * descriptions_.cols()));
      }
    }
  }
  descriptions_.col(static_cast<Eigen::Index>(*entry->column)) =
      Eigen::Map<const Eigen::VectorXf>(description.data(), dimension);
}

std::vector<std::size_t> NodeIndex::described_like(std::span<const float> unit,
                                                   float min_cosine) const {
  std::vector<std::size_t> nodes;
  const auto used = static_cast<Eigen::Index>(column_node_.size());
  if (used == 0 || static_cast<Eigen::Index>(unit.size()) != descriptions_.rows()) return nodes;
  const Eigen::VectorXf cosines =
      descriptions_.leftCols(used).transpose() *
      Eigen::Map<const Eigen::VectorXf>(unit.data(), static_cast<Eigen::Index>(unit.size()));
  for (Eigen::Index c = 0; c < used; ++c) {
    if (cosines[c] >= min_cosine && column_node_[static_cast<std::size_t>(c)] != kNoNode) {
      nodes.push_back(column_node_[static_cast<std::size_t>(c)]);
    }
  }
  return nodes;
}

std::vector<std::size_t> NodeIndex::undescribed() const {
  std::vector<std::size_t> nodes;
  for (std::size_t n = 0; n < entries_.size(); ++n) {
    if (entries_[n] && !entries_[n]->column) nodes.push_back(n);
  }
  return nodes;
}

void NodeIndex::clear() {
  max_diagonal_ = 0;
  entries_.clear();
  cells_.clear();
  labels_.clear();
  descriptions_.resize(0, 0);
  column_node_.clear();
  free_columns_.clear();
}

std::vector<std::size_t> NodeIndex::near(const Eigen::Vector3d& centre, double radius) const {
  using Cell = std::array<std::int64_t, 3>;
  Cell low{}, high{};
  double touched = 1;
  for (int axis = 0; axis < 3; ++axis) {
    low[axis] = static_cast<std::int64_t>(std::floor((centre[axis] - radius) / cell_));
    high[axis] = static_cast<std::int64_t>(std::floor((centre[axis] + radius) / cell_));
    touched *= double(high[axis] - low[axis] + 1);
  }
  std::vector<std::size_t> nodes;
  // A ball that touches more cells than are filled (a radius grown with one huge box) looks at
  // the filled cells instead, in the order the walk over the ball would take them: the cost stays
  // within the number of nodes whatever the radius, and the answer is the same.
  if (touched > double(cells_.size())) {
    std::vector<std::pair<Cell, const std::vector<std::size_t>*>> inside;
    for (const auto& [cell, filed] : cells_) {
      const Cell at = coordinates(cell);
      if (at[0] >= low[0] && at[0] <= high[0] && at[1] >= low[1] && at[1] <= high[1] &&
          at[2] >= low[2] && at[2] <= high[2]) {
        inside.emplace_back(at, &filed);
      }
    }
    std::sort(inside.begin(), inside.end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
    for (const auto& [at, filed] : inside) nodes.insert(nodes.end(), filed->begin(), filed->end());
    return nodes;
  }
  for (std::int64_t x = low[0]; x <= high[0]; ++x) {
    for (std::int64_t y = low[1]; y <= high[1]; ++y) {
      for (std::int64_t z = low[2]; z <= high[2]; ++z) {
        auto it = cells_.find(key(x, y, z));
        if (it != cells_.end()) nodes.insert(nodes.end(), it->second.begin(), it->second.end());
      }
    }
  }
  return nodes;
}

}  // namespace lost3dsg
