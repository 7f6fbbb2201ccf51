#include "engine/tracking/similarity_models.h"

#include "engine/embedding/http_encoder.h"
#include "engine/embedding/minilm.h"
#include "engine/similarity/word_vectors.h"
#include "engine/similarity/wordnet.h"

namespace lost3dsg {

namespace {

Lexicon default_lexicon() { return {&WordVectors::shared_default(), WordNet::shared_default()}; }

}  // namespace

std::unique_ptr<SentenceEncoder> sentence_encoder(const ModelsConfig& config) {
  if (config.embedding_url.empty()) return MiniLm::load();
  HttpEncoderConfig server;
  server.base_url = config.embedding_url;
  server.model = config.embedding_model;
  server.api_key_env = config.embedding_api_key_env;
  return std::make_unique<HttpEncoder>(server);
}

SimilarityModels SimilarityModels::load_default() { return from_config(ModelsConfig{}); }

SimilarityModels SimilarityModels::from_config(const ModelsConfig& config) {
  std::shared_ptr<SentenceEncoder> sentences = sentence_encoder(config);
  return SimilarityModels(default_lexicon(), std::move(sentences));
}

}  // namespace lost3dsg
