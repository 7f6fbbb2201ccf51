// engine/store/embedding_cache.h: sentence embeddings cached in the database by (model, text).
// Contract: a text is embedded by the model once per database, until `lost3dsg compact` drops it
// from the cache (engine/store/compaction.h); vectors of different models never mix (the model id
// is part of the key). Writes join the caller's transaction.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "engine/embedding/sentence_encoder.h"
#include "engine/store/store.h"

namespace lost3dsg {

class CachedEncoder final : public SentenceEncoder {
 public:
  //! `store` and `model` must outlive this object.
  CachedEncoder(Store& store, SentenceEncoder& model) : db_(store.db()), model_(model) {}

  const std::string& model_id() const override { return model_.model_id(); }
  int dimension() const override { return model_.dimension(); }
  //! Cached vectors come from the database; the others are embedded in one batch and stored.
  std::vector<std::vector<float>> embed(std::span<const std::string> texts) override;

  //! The stored vector of `text`, without asking the model; nullopt if it was never embedded.
  std::optional<std::vector<float>> cached(const std::string& text);

  //! Texts the model was asked to embed so far (for tests and statistics).
  std::int64_t model_texts() const { return model_texts_; }

 private:
  Database& db_;
  SentenceEncoder& model_;
  std::int64_t model_texts_ = 0;
};

//! Little-endian float32 bytes of `vector`, as stored in BLOB columns.
std::vector<std::byte> to_blob(std::span<const float> vector);
//! The inverse of to_blob; throws std::runtime_error when the size is not a multiple of 4.
std::vector<float> from_blob(std::span<const std::byte> blob);

}  // namespace lost3dsg
