#include "engine/tracking/hierarchy.h"

#include <algorithm>
#include <cmath>

namespace lost3dsg {

namespace {

// The area the footprint of `object` shares with the surface's, when it can rest on it: a
// positive area, or, for a footprint of no area (a box that is a point or a line, which ingest
// accepts), 0 when its centre is within the surface's footprint.
std::optional<double> footprint_overlap(const Box& object, const Box& surface) {
  const double dx =
      std::min(object.max.x(), surface.max.x()) - std::max(object.min.x(), surface.min.x());
  const double dy =
      std::min(object.max.y(), surface.max.y()) - std::max(object.min.y(), surface.min.y());
  if (dx > 0 && dy > 0) return dx * dy;
  const Eigen::Vector3d size = object.size(), centre = object.center();
  const bool no_area = size.x() <= 0 || size.y() <= 0;
  const bool within = centre.x() >= surface.min.x() && centre.x() <= surface.max.x() &&
                      centre.y() >= surface.min.y() && centre.y() <= surface.max.y();
  if (no_area && within) return 0.0;
  return std::nullopt;
}

}  // namespace

bool at_resting_height(const Box& object, const Box& surface, const HierarchyConfig& config) {
  return std::abs(object.min.z() - surface.max.z()) <= config.support_height_tolerance;
}

std::optional<std::int64_t> parent_for(const Node& node, const std::vector<Node>& live,
                                       const HierarchyConfig& config) {
  if (node.layer == Layer::kRoom) return std::nullopt;
  if (node.layer == Layer::kObject) {
    std::optional<std::int64_t> best;
    double best_overlap = -1;
    for (const Node& surface : live) {
      if (surface.layer != Layer::kSupport || surface.id == node.id) continue;
      if (surface.state != NodeState::kPersistent) continue;
      if (!at_resting_height(node.box, surface.box, config)) continue;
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
