#include "engine/node_index.h"

#include <algorithm>
#include <cmath>

namespace lost3dsg {

namespace {

void erase_value(std::vector<std::size_t>& values, std::size_t value) {
  auto it = std::find(values.begin(), values.end(), value);
  if (it == values.end()) return;
  *it = values.back();
  values.pop_back();
}

}  // namespace

// 21 bits per axis: +-1,048,576 cells, +-1,000 km at 1 m cells.
std::int64_t NodeIndex::key(std::int64_t x, std::int64_t y, std::int64_t z) {
  constexpr std::int64_t kBias = 1 << 20, kMask = (1 << 21) - 1;
  return (((x + kBias) & kMask) << 42) | (((y + kBias) & kMask) << 21) | ((z + kBias) & kMask);
}

std::int64_t NodeIndex::cell_of(const Eigen::Vector3d& point) const {
  return key(static_cast<std::int64_t>(std::floor(point.x() / cell_)),
             static_cast<std::int64_t>(std::floor(point.y() / cell_)),
             static_cast<std::int64_t>(std::floor(point.z() / cell_)));
}

void NodeIndex::place(std::size_t node, const Box& box, const std::string& label) {
  if (entries_.size() <= node) entries_.resize(node + 1);
  const std::int64_t cell = cell_of(box.center());
  max_diagonal_ = std::max(max_diagonal_, box.size().norm());
  std::optional<Entry>& entry = entries_[node];
  if (entry && entry->cell == cell && entry->label == label) return;
  if (entry) {
    erase_value(cells_[entry->cell], node);
    erase_value(labels_[entry->label], node);
    if (labels_[entry->label].empty()) labels_.erase(entry->label);
  }
  entry = Entry{cell, label};
  cells_[cell].push_back(node);
  labels_[label].push_back(node);
}

void NodeIndex::clear() {
  max_diagonal_ = 0;
  entries_.clear();
  cells_.clear();
  labels_.clear();
}

std::vector<std::size_t> NodeIndex::near(const Eigen::Vector3d& centre, double radius) const {
  std::vector<std::size_t> nodes;
  const auto low = [&](double v) { return static_cast<std::int64_t>(std::floor((v - radius) / cell_)); };
  const auto high = [&](double v) { return static_cast<std::int64_t>(std::floor((v + radius) / cell_)); };
  for (std::int64_t x = low(centre.x()); x <= high(centre.x()); ++x) {
    for (std::int64_t y = low(centre.y()); y <= high(centre.y()); ++y) {
      for (std::int64_t z = low(centre.z()); z <= high(centre.z()); ++z) {
        auto it = cells_.find(key(x, y, z));
        if (it != cells_.end()) nodes.insert(nodes.end(), it->second.begin(), it->second.end());
      }
    }
  }
  return nodes;
}

}  // namespace lost3dsg
