#include "engine/hierarchy.h"

#include <algorithm>
#include <cmath>

namespace lost3dsg {

namespace {

// The area the footprints share; nullopt when they are apart. A footprint of no area (a box
// that is a point or a line, which ingest accepts) inside the other's shares 0, and still rests.
std::optional<double> footprint_overlap(const Box& a, const Box& b) {
  double dx = std::min(a.max.x(), b.max.x()) - std::max(a.min.x(), b.min.x());
  double dy = std::min(a.max.y(), b.max.y()) - std::max(a.min.y(), b.min.y());
  if (dx < 0 || dy < 0) return std::nullopt;
  return dx * dy;
}

}  // namespace

std::optional<std::int64_t> parent_for(const Node& node, const std::vector<Node>& live,
                                       const UpdateConfig& config) {
  if (node.layer == Layer::kRoom) return std::nullopt;
  if (node.layer == Layer::kObject) {
    std::optional<std::int64_t> best;
    double best_overlap = -1;
    for (const Node& surface : live) {
      if (surface.layer != Layer::kSupport || surface.id == node.id) continue;
      if (surface.state != NodeState::kPersistent) continue;
      if (std::abs(node.box.min.z() - surface.box.max.z()) > config.support_height_tolerance) continue;
      const std::optional<double> overlap = footprint_overlap(node.box, surface.box);
      if (overlap && *overlap > best_overlap) {
        best_overlap = *overlap;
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
