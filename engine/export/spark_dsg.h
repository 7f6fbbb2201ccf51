// engine/export/spark_dsg.h: the scene as spark_dsg JSON (the scene graph library of Hydra),
// version 1.1.3, and such a file read back as a prior map (docs/planning.md, "spark_dsg").
// Rooms go to the ROOMS layer as RoomNodeAttributes; surfaces and objects to the OBJECTS layer
// as ObjectNodeAttributes, surfaces marked in their metadata and linked to their objects; what
// spark_dsg has no field for (material, description, state, the sighting counters, map names)
// goes in each node's metadata under "lost3dsg", which a round trip keeps.
// Contract: the export is deterministic (nodes and edges by node id). parse_spark_dsg() reads
// every version since 1.0.0 and changes nothing; it refuses a file that is not spark_dsg, or
// that it cannot map, with SparkDsgError naming the field and the value. import_spark_dsg()
// writes one map revision through RevisionWriter, all or nothing.
// Thread safety: uses the Store's thread.
#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/store/scene_graph.h"
#include "engine/store/store.h"

namespace lost3dsg {

class SparkDsgError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

//! The scene right after `revision` as a spark_dsg 1.1.3 graph.
nlohmann::json export_spark_dsg(Store& store, std::int64_t revision);

//! A node of a spark_dsg file as lost3dsg would store it.
struct ImportedNode {
  std::uint64_t symbol = 0;           //!< its spark_dsg id, for messages
  Node node;                          //!< id and parent_id unset; see parent
  std::optional<std::size_t> parent;  //!< index in ImportedGraph::nodes
};

//! What a spark_dsg file holds that lost3dsg keeps: rooms, surfaces and objects, parents before
//! children; and what it left out, in words.
struct ImportedGraph {
  std::vector<ImportedNode> nodes;
  std::string version;               //!< "1.1.3"; "1.0.0" for a file without a header
  std::vector<std::string> skipped;  //!< e.g. "12 nodes of layer PLACES"
};

//! Reads a spark_dsg graph. Throws SparkDsgError naming the member and value it cannot use.
ImportedGraph parse_spark_dsg(const nlohmann::json& file);

//! Adds the graph's nodes to the scene as one map revision whose events give `reason`; returns
//! the revision. Throws SparkDsgError, before writing anything, for a room or surface whose name
//! the database already has.
std::int64_t import_spark_dsg(Store& store, const ImportedGraph& graph, const std::string& reason);

}  // namespace lost3dsg
