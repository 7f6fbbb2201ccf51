// tests/support/installed_models.h: the offline similarity models, loaded once per test
// binary, for tests that skip themselves when the models are not installed; and a fixed
// description embedding to hand a phrase scorer. For tests only.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "engine/tracking/similarity_models.h"
#include "query/phrase_scorer.h"

namespace lost3dsg::testing {

//! The installed models, or null with the reason in `why` (they are loaded at the first call
//! and kept until the process ends).
inline const SimilarityModels* installed_models(std::string& why) {
  static std::string reason;
  static const SimilarityModels* models = []() -> const SimilarityModels* {
    try {
      return new SimilarityModels(SimilarityModels::load_default());
    } catch (const std::exception& error) {
      reason = error.what();
      return nullptr;
    }
  }();
  why = reason;
  return models;
}

//! Serves one node's description embedding, whatever node is asked for.
class OneVector : public query::DescriptionVectors {
 public:
  explicit OneVector(std::vector<float> vector) : vector_(std::move(vector)) {}
  std::span<const float> find(std::int64_t) override { return vector_; }

 private:
  std::vector<float> vector_;
};

}  // namespace lost3dsg::testing
