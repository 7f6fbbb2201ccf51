// engine/similarity_models.h: the models the scene update and the query layer compare with.
#pragma once

#include <memory>

#include "engine/embedding/sentence_encoder.h"
#include "engine/similarity/lsf.h"

namespace lost3dsg {

//! Word vectors and WordNet for labels, colours and materials; a sentence encoder for
//! descriptions. Any part may be absent (then that knowledge drops out of the LSF).
class SimilarityModels {
 public:
  SimilarityModels() = default;
  //! Borrowed models; `sentences` may be null (descriptions then drop out of the LSF).
  SimilarityModels(Lexicon lexicon, SentenceEncoder* sentences)
      : lexicon_(lexicon), sentences_(sentences) {}

  //! The offline defaults from data_dir(): GloVe word vectors, WordNet, all-MiniLM-L6-v2.
  //! Throws std::runtime_error naming a missing model file and how to get it (./setup.sh).
  static SimilarityModels load_default();

  const Lexicon& lexicon() const { return lexicon_; }
  SentenceEncoder* sentences() const { return sentences_; }

 private:
  Lexicon lexicon_;
  SentenceEncoder* sentences_ = nullptr;
  std::shared_ptr<SentenceEncoder> owned_sentences_;
};

}  // namespace lost3dsg
