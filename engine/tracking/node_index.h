// engine/tracking/node_index.h: the scene update's candidate search. Node indices by place (a
// uniform grid over box centres), by label, and by description embedding (one matrix product per
// query), so that a frame looks at the nodes near its detections and at the nodes described
// alike, not at every node in the store.
// Contract: the index holds whatever it was told (place/erase); it never reads the nodes.
// Queries return supersets by cell; callers apply their exact gate. Not thread-safe.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

#include <Eigen/Dense>

#include "engine/base/geometry.h"

namespace lost3dsg {

class NodeIndex {
 public:
  //! `cell`: edge of the grid's cubes, metres.
  explicit NodeIndex(double cell = 1.0) : cell_(cell) {}

  //! Files node `node` (an index chosen by the caller) under its box, label and description
  //! embedding (a unit vector; empty: none), moving it if it was filed before. Every description
  //! of one index has the same dimension (one sentence model); a vector of another dimension
  //! throws std::invalid_argument.
  void place(std::size_t node, const Box& box, const std::string& label,
             std::span<const float> description);
  void clear();

  //! Every node whose box centre may lie within `radius` of `centre` (the cells the ball
  //! touches), in no particular order. Its cost is bounded by the number of nodes, whatever the
  //! radius.
  std::vector<std::size_t> near(const Eigen::Vector3d& centre, double radius) const;
  //! Nodes whose description has a cosine of at least `min_cosine` with `unit` (a unit vector
  //! of the index's dimension; another dimension finds nothing).
  std::vector<std::size_t> described_like(std::span<const float> unit, float min_cosine) const;
  //! Nodes filed without a description.
  std::vector<std::size_t> undescribed() const;
  //! Nodes by label.
  const std::map<std::string, std::vector<std::size_t>>& by_label() const { return labels_; }
  //! The largest box diagonal ever placed (a gate that grows with size needs it).
  double max_diagonal() const { return max_diagonal_; }

 private:
  struct Entry {
    std::int64_t cell;
    std::string label;
    std::optional<std::size_t> column;  // in descriptions_; none: no description
  };
  std::int64_t cell_of(const Eigen::Vector3d& point) const;
  static std::int64_t key(std::int64_t x, std::int64_t y, std::int64_t z);
  static std::array<std::int64_t, 3> coordinates(std::int64_t key);

  double cell_;
  double max_diagonal_ = 0;
  std::vector<std::optional<Entry>> entries_;  // by node
  std::unordered_map<std::int64_t, std::vector<std::size_t>> cells_;
  std::map<std::string, std::vector<std::size_t>> labels_;
  Eigen::MatrixXf descriptions_;          // one column per described node, dimension x capacity
  std::vector<std::size_t> column_node_;  // column -> node; columns_used_ = its size
  std::vector<std::size_t> free_columns_;
};

}  // namespace lost3dsg
