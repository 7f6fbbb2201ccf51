#include "engine/similarity_models.h"

#include "engine/embedding/minilm.h"
#include "engine/similarity/word_vectors.h"
#include "engine/similarity/wordnet.h"

namespace lost3dsg {

SimilarityModels SimilarityModels::load_default() {
  SimilarityModels models;
  models.owned_sentences_ = MiniLm::load();
  models.sentences_ = models.owned_sentences_.get();
  models.lexicon_.word_vectors = &WordVectors::shared_default();
  models.lexicon_.wordnet = WordNet::shared_default();
  return models;
}

}  // namespace lost3dsg
