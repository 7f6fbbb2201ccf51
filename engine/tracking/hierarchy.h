// engine/tracking/hierarchy.h: rooms -> supporting surfaces -> objects ("belongs to" edges).
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "engine/store/scene_graph.h"
#include "engine/tracking/update_config.h"

namespace lost3dsg {

//! Whether an object's bottom is within support_height_tolerance of a surface's top: the height
//! at which it can rest on that surface.
bool at_resting_height(const Box& object, const Box& surface, const HierarchyConfig& config);

//! The parent a node should have among `live` nodes: for an object, the supporting surface it
//! rests on (its bottom within support_height_tolerance of the surface's top, footprints
//! overlapping, or a footprint of no area within the surface's; the largest overlap wins), else the
//! room containing its box centre; for a surface, the room containing its centre; rooms have none.
std::optional<std::int64_t> parent_for(const Node& node, const std::vector<Node>& live,
                                       const HierarchyConfig& config);

}  // namespace lost3dsg
