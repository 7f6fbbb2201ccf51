#include "eval/footprint.h"

#include "eval/temp_dir.h"

namespace lost3dsg::sim {

namespace {

using nlohmann::json;

std::int64_t file_bytes(Store& store) {
  auto pages =
      store.db().prepare("SELECT page_count * page_size FROM pragma_page_count, pragma_page_size");
  return pages.step() ? pages.column_int(0) : 0;
}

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
  auto count = store.db().prepare("SELECT COUNT(*) FROM nodes WHERE layer <> 'room'");
  if (count.step()) out.nodes = count.column_int(0);
  auto stat = store.db().prepare(
      "SELECT s.name, SUM(s.payload), SUM(s.pgsize) FROM dbstat s GROUP BY s.name");
  while (stat.step()) out.tables[stat.column_text(0)] = {stat.column_int(1), stat.column_int(2)};
  out.file_bytes = file_bytes(store);
  const TempDir scratch;
  Store empty = Store::open(scratch.path() / "empty.db", OpenMode::kCreate);
  out.empty_file_bytes = file_bytes(empty);
  return out;
}

json footprint_json(const Footprint& f) {
  std::int64_t sums[kPurposes] = {};
  json tables = json::object();
  for (const auto& [name, bytes] : f.tables) {
    tables[name] = {{"payload", bytes.first}, {"pages", bytes.second}};
    sums[purpose_of(name)] += bytes.first;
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
