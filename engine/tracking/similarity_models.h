// engine/tracking/similarity_models.h: the models the scene update and the query layer compare
// with, and the configuration that chooses the sentence model (ModelsConfig).
#pragma once

#include <memory>
#include <string>

#include "engine/embedding/sentence_encoder.h"
#include "engine/similarity/lsf.h"

namespace lost3dsg {

//! Which sentence model embeds descriptions (docs/embeddings.md); the word vectors and WordNet of
//! labels, colours and materials are always the offline ones. The "models" group of a --config
//! file (UpdateConfig::models); its flat keys are these names.
struct ModelsConfig {
  //! "": the offline all-MiniLM-L6-v2; else the root of an OpenAI-compatible /v1/embeddings server
  //! (http:// or https://, e.g. "http://127.0.0.1:8080") that embeds every description instead.
  std::string embedding_url;
  //! The server's model name; required with embedding_url (the offline model takes none).
  std::string embedding_model;
  //! NAME of the environment variable holding the server's API key (never the key itself); an
  //! empty name sends no key. The default is HttpEncoderConfig's (a test keeps them equal).
  std::string embedding_api_key_env = "LOST3DSG_EMBEDDING_API_KEY";
  //! "": no vision-language model (the default); else the root of an OpenAI-compatible
  //! /v1/chat/completions server that `lost3dsg perceive` asks for the objects in an image
  //! (ingest/vlm_adapter.h).
  std::string vision_url;
  //! The server's model name; required with vision_url.
  std::string vision_model;
  //! NAME of the environment variable holding that server's API key (never the key itself).
  std::string vision_api_key_env = "LOST3DSG_VISION_API_KEY";
};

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
  static SimilarityModels from_config(const ModelsConfig& config);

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
std::unique_ptr<SentenceEncoder> sentence_encoder(const ModelsConfig& config);

}  // namespace lost3dsg
