// engine/store/rows.h: the schema's column lists and row mappers, written once (schema/,
// docs/schema.md). For the store's own statements and for the query planner, which composes its
// SQL from these pieces; nothing else reads or writes rows.
#pragma once

#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "engine/base/frame.h"
#include "engine/store/scene_graph.h"
#include "engine/store/sqlite.h"

namespace lost3dsg::rows {

//! The 12 columns of a node's state that node_versions holds too, in read_node()'s order from
//! `state`: state, parent_id, label, color, material, description, min_x .. max_z, each prefixed
//! with `alias` ("n." for nodes, "v." for node_versions, "" for none).
std::string node_state_columns(std::string_view alias);
//! The 18 columns read_node() reads from `nodes`: id, layer, name, the state columns,
//! first_seen_seq, last_seen_seq, observations.
const std::string& node_columns();

//! The node in columns first..first+17 of `row`, laid out as node_columns().
Node read_node(const Statement& row, int first = 0);
//! The box in columns first..first+5 of `row`: min_x, min_y, min_z, max_x, max_y, max_z.
Box read_box(const Statement& row, int first);
//! Binds min_x, min_y, min_z, max_x, max_y, max_z to parameters first..first+5.
void bind_box(Statement& stmt, int first, const Box& box);
//! Binds the node's state to parameters first..first+16 in node_columns()' order after id.
void bind_state(Statement& stmt, int first, const Node& node);

//! The JSON of revisions.camera: "position" [x, y, z], "orientation" [x, y, z, w] (world_T_camera
//! of the optical frame), "intrinsics" {width, height, fx, fy, cx, cy} and "range" [near, far].
nlohmann::json camera_json(const Camera& camera);
//! The camera in a revisions.camera JSON text; throws std::runtime_error naming the member when
//! a member is missing or not of its type (a file another program wrote).
Camera read_camera_json(std::string_view text);

//! Unix seconds now: what the store writes in revisions.applied_at and dead_letters.received_at.
double wall_clock();

Layer parse_layer(std::string_view text);
NodeState parse_state(std::string_view text);
Mode parse_mode(std::string_view text);

}  // namespace lost3dsg::rows
