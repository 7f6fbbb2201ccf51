// engine/node_index.h: the scene update's candidate search. Node indices by place (a uniform
// grid over box centres) and by label, so that a frame looks at the nodes near its detections
// and at the nodes of similar labels, not at every node in the store.
// Contract: the index holds whatever it was told (place/erase); it never reads the nodes.
// Queries return supersets by cell; callers apply their exact gate. Not thread-safe.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "engine/geometry.h"

namespace lost3dsg {

class NodeIndex {
 public:
  //! `cell`: edge of the grid's cubes, metres.
  explicit NodeIndex(double cell = 1.0) : cell_(cell) {}

  //! Files node `node` (an index chosen by the caller) under its box and label, moving it if it
  //! was filed before.
  void place(std::size_t node, const Box& box, const std::string& label);
  void clear();

  //! Every node whose box centre may lie within `radius` of `centre` (the cells the ball
  //! touches), in no particular order.
  std::vector<std::size_t> near(const Eigen::Vector3d& centre, double radius) const;
  //! Nodes by label.
  const std::map<std::string, std::vector<std::size_t>>& by_label() const { return labels_; }
  //! The largest box diagonal ever placed (a gate that grows with size needs it).
  double max_diagonal() const { return max_diagonal_; }

 private:
  struct Entry {
    std::int64_t cell;
    std::string label;
  };
  std::int64_t cell_of(const Eigen::Vector3d& point) const;
  static std::int64_t key(std::int64_t x, std::int64_t y, std::int64_t z);

  double cell_;
  double max_diagonal_ = 0;
  std::vector<std::optional<Entry>> entries_;  // by node
  std::unordered_map<std::int64_t, std::vector<std::size_t>> cells_;
  std::map<std::string, std::vector<std::size_t>> labels_;
};

}  // namespace lost3dsg
