// query/semantic_scorer.h: phrase scoring with the similarity models of the LSF
// (engine/similarity): the head word against labels and names by word vectors and WordNet
// (compare_terms: "cup" finds a mug), colour words against colours by the colour table
// (compare_colours: "crimson" finds red), material words by word vectors and WordNet ("metal"
// finds steel), and a phrase with details ("the mug with the blue logo") against the nodes'
// aggregated description embeddings (node_embeddings) by the sentence model.
// The components and weights are those of LexicalScorer (docs/query-language.md, "Scoring");
// only the similarity of each component differs. Deterministic for a given model.
// Thread safety: as the sentence encoder it uses (MiniLM: one thread at a time).
#pragma once

#include "engine/tracking/similarity_models.h"
#include "query/phrase_scorer.h"

namespace lost3dsg::query {

class SemanticScorer : public PhraseScorer {
 public:
  //! `models` parts may be absent: without word vectors labels and materials fall back to
  //! WordNet alone (or drop out), without a sentence encoder details are matched as words.
  //! `options`: how terms and colours compare (semantics, colour metric); its weights are not
  //! used (the phrase's components have their own, docs/query-language.md).
  explicit SemanticScorer(SimilarityModels models, LsfOptions options = LsfOptions::ours());

  std::string name() const override { return "semantic"; }
  std::unique_ptr<PreparedPhrase> prepare(const Phrase& phrase) const override;
  double match_threshold() const override { return 0.5; }
  double count_threshold() const override { return 0.85; }
  std::optional<std::string> description_model() const override;

 private:
  SimilarityModels models_;
  LsfOptions options_;
};

}  // namespace lost3dsg::query
