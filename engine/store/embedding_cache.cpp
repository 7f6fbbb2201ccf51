#include "engine/store/embedding_cache.h"

#include <bit>
#include <cstring>
#include <map>
#include <stdexcept>

namespace lost3dsg {

static_assert(std::endian::native == std::endian::little, "BLOBs are little-endian float32");

std::vector<std::byte> to_blob(std::span<const float> vector) {
  std::vector<std::byte> blob(vector.size_bytes());
  std::memcpy(blob.data(), vector.data(), blob.size());
  return blob;
}

std::vector<float> from_blob(std::span<const std::byte> blob) {
  if (blob.size() % sizeof(float) != 0) {
    throw std::runtime_error("embedding BLOB of " + std::to_string(blob.size()) +
                             " bytes is not a float32 vector");
  }
  std::vector<float> vector(blob.size() / sizeof(float));
  std::memcpy(vector.data(), blob.data(), blob.size());
  return vector;
}

std::optional<std::vector<float>> CachedEncoder::cached(const std::string& text) {
  auto lookup = db_.prepare_cached("SELECT vector FROM embeddings WHERE model = ?1 AND text = ?2");
  lookup.bind(1, model_id()).bind(2, text);
  if (!lookup.step()) return std::nullopt;
  return from_blob(lookup.column_blob(0));
}

std::vector<std::vector<float>> CachedEncoder::embed(std::span<const std::string> texts) {
  std::vector<std::vector<float>> result(texts.size());
  std::map<std::string, std::vector<std::size_t>> missing;  // text -> positions in `texts`
  for (std::size_t i = 0; i < texts.size(); ++i) {
    if (std::optional<std::vector<float>> vector = cached(texts[i])) {
      result[i] = std::move(*vector);
    } else {
      missing[texts[i]].push_back(i);
    }
  }
  if (missing.empty()) return result;
  std::vector<std::string> batch;
  batch.reserve(missing.size());
  for (const auto& [text, positions] : missing) batch.push_back(text);
  std::vector<std::vector<float>> vectors = model_.embed(batch);
  model_texts_ += static_cast<std::int64_t>(batch.size());
  auto insert = db_.prepare_cached(
      "INSERT OR IGNORE INTO embeddings (model, text, dim, vector) VALUES (?1, ?2, ?3, ?4)");
  for (std::size_t b = 0; b < batch.size(); ++b) {
    insert.bind(1, model_id())
        .bind(2, batch[b])
        .bind(3, static_cast<std::int64_t>(vectors[b].size()));
    insert.bind_blob(4, to_blob(vectors[b]));
    insert.run();
    for (std::size_t i : missing[batch[b]]) result[i] = vectors[b];
  }
  return result;
}

}  // namespace lost3dsg
