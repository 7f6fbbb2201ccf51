// engine/tracking/similarity_models.h: the models the scene update and the query layer compare with.
#pragma once

#include <memory>

#include "engine/embedding/sentence_encoder.h"
#include "engine/similarity/lsf.h"
#include "engine/tracking/update_config.h"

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
  //! The defaults, with the sentence encoder of `config` (sentence_encoder(config)).
  //! Throws as load_default() and sentence_encoder() do.
  static SimilarityModels from_config(const UpdateConfig& config);

  const Lexicon& lexicon() const { return lexicon_; }
  SentenceEncoder* sentences() const { return sentences_; }

 private:
  SimilarityModels(Lexicon lexicon, std::shared_ptr<SentenceEncoder> owned_sentences)
      : lexicon_(lexicon),
        sentences_(owned_sentences.get()),
        owned_sentences_(std::move(owned_sentences)) {}

  Lexicon lexicon_;
  SentenceEncoder* sentences_ = nullptr;
  std::shared_ptr<SentenceEncoder> owned_sentences_;
};

//! The sentence model `config` names: an HttpEncoder for config.embedding_url (its model and
//! API key variable; the server is first contacted by embed()), else MiniLm::load(). Throws
//! std::runtime_error naming a missing model file, or std::invalid_argument for a server
//! configuration HttpEncoder refuses (UpdateConfig::validate() names the key first).
std::unique_ptr<SentenceEncoder> sentence_encoder(const UpdateConfig& config);

}  // namespace lost3dsg
