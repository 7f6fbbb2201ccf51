#include "eval/footprint.h"

#include "engine/store/scene_reader.h"
#include "eval/temp_dir.h"

namespace lost3dsg::sim {

namespace {

using nlohmann::json;

// What each table (with its indexes) holds, for bytes per object.
enum Purpose { kGraph, kNodeEmbeddings, kEmbeddingCache, kHistory, kOther, kPurposes };
Purpose purpose_of(const std::string& table) {
  auto starts = [&](const char* prefix) { return table.rfind(prefix, 0) == 0; };
  if (starts("node_embeddings")) return kNodeEmbeddings;
  if (starts("embeddings") || starts("sqlite_autoindex_embeddings")) return kEmbeddingCache;
  if (starts("node_versions") || starts("observations") || starts("events") ||
      starts("revisions") || starts("sqlite_autoindex_observations") ||
      starts("sqlite_autoindex_node_versions"))
    return kHistory;
  if (starts("node") || starts("sqlite_autoindex_node")) return kGraph;  // nodes, boxes, votes
  return kOther;
}

}  // namespace

Footprint measure_footprint(Store& store) {
  Footprint out;
  for (const auto& [layer, count] : SceneReader(store).nodes_per_layer())
    if (layer != Layer::kRoom) out.nodes += count;
  out.tables = store.space_by_table();
  out.file_bytes = store.file_bytes();
  const TempDir scratch;
  out.empty_file_bytes = Store::open(scratch.path() / "empty.db", OpenMode::kCreate).file_bytes();
  return out;
}

json footprint_json(const Footprint& f) {
  std::int64_t sums[kPurposes] = {};
  json tables = json::object();
  for (const auto& [name, space] : f.tables) {
    tables[name] = {{"payload", space.payload}, {"pages", space.pages}};
    sums[purpose_of(name)] += space.payload;
  }
  std::int64_t all = 0;
  for (std::int64_t sum : sums) all += sum;
  const double n = f.nodes > 0 ? static_cast<double>(f.nodes) : 1.0;
  return {{"nodes", f.nodes},
          {"file_bytes", f.file_bytes},
          {"empty_file_bytes", f.empty_file_bytes},
          {"bytes_per_object",
           {{"graph", sums[kGraph] / n},
            {"node_embeddings", sums[kNodeEmbeddings] / n},
            {"embedding_cache", sums[kEmbeddingCache] / n},
            {"history", sums[kHistory] / n},
            {"all", all / n},
            {"file_growth", static_cast<double>(f.file_bytes - f.empty_file_bytes) / n}}},
          {"tables", tables}};
}

}  // namespace lost3dsg::sim
