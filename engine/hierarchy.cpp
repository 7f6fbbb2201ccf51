#include "engine/hierarchy.h"

#include <algorithm>
#include <cmath>

namespace lost3dsg {

namespace {

double footprint_overlap(const Box& a, const Box& b) {
  double dx = std::min(a.max.x(), b.max.x()) - std::max(a.min.x(), b.min.x());
  double dy = std::min(a.max.y(), b.max.y()) - std::max(a.min.y(), b.min.y());
  return dx > 0 && dy > 0 ? dx * dy : 0.0;
}

}  // namespace

std::optional<std::int64_t> parent_for(const Node& node, const std::vector<Node>& live,
                                       const UpdateConfig& config) {
  if (node.layer == Layer::kRoom) return std::nullopt;
  if (node.layer == Layer::kObject) {
    std::optional<std::int64_t> best;
    double best_overlap = 0;
    for (const Node& surface : live) {
      if (surface.layer != Layer::kSupport || surface.id == node.id) continue;
      if (surface.state != NodeState::kPersistent) continue;
      if (std::abs(node.box.min.z() - surface.box.max.z()) > config.support_height_tolerance) continue;
      double overlap = footprint_overlap(node.box, surface.box);
      if (overlap > best_overlap) {
        best_overlap = overlap;
        best = surface.id;
      }
    }
    if (best) return best;
  }
  Eigen::Vector3d center = node.box.center();
  for (const Node& room : live) {
    if (room.layer == Layer::kRoom && room.box.contains(center)) return room.id;
  }
  return std::nullopt;
}

}  // namespace lost3dsg
