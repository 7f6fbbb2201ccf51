// The semantic phrase scorer (query/semantic_scorer.h) with the installed offline models: it
// finds what the words mean, not only what they spell. Skipped when the models are missing
// (./setup.sh installs them).
#include <gtest/gtest.h>

#include <memory>

#include "query/parser.h"
#include "query/semantic_scorer.h"
#include "tests/support/installed_models.h"

namespace lost3dsg::query {
namespace {

using testing::OneVector;

class SemanticScorerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    models_ = testing::installed_models(skipped_);
    if (models_ == nullptr) GTEST_SKIP() << "models not installed: " << skipped_;
    scorer_ = std::make_unique<SemanticScorer>(*models_);
  }

  double score(const std::string& query, const NodeText& node) {
    const Query parsed = parse(query);
    return scorer_->prepare(parsed.subject)->score(node, 0);
  }

  static NodeText node(std::string_view label, std::optional<std::string_view> color,
                       std::optional<std::string_view> material) {
    NodeText text;
    text.label = label;
    text.color = color;
    text.material = material;
    return text;
  }

  const SimilarityModels* models_ = nullptr;
  std::string skipped_;
  std::unique_ptr<SemanticScorer> scorer_;
};

TEST_F(SemanticScorerTest, ColourNamesMeanColours) {
  const double red = score("where is the crimson hammer", node("hammer", "red", "metal"));
  const double blue = score("where is the crimson hammer", node("hammer", "blue", "metal"));
  EXPECT_GT(red, blue);
  EXPECT_GE(red, scorer_->count_threshold());
}

TEST_F(SemanticScorerTest, MaterialsKnowTheirKinds) {
  const double steel = score("find metal objects", node("ruler", "silver", "steel"));
  const double plastic = score("find metal objects", node("bottle", "clear", "plastic"));
  EXPECT_GE(steel, scorer_->match_threshold());
  EXPECT_LT(plastic, scorer_->match_threshold());
  EXPECT_GT(score("where is the wooden thing", node("spoon", "brown", "wood")),
            score("where is the wooden thing", node("mug", "white", "ceramic")));
}

TEST_F(SemanticScorerTest, LabelsMatchSynonymsNotStrangers) {
  EXPECT_GE(score("where is the couch", node("sofa", std::nullopt, std::nullopt)),
            scorer_->match_threshold());
  EXPECT_LT(score("where is the hammer", node("banana", std::nullopt, std::nullopt)),
            scorer_->match_threshold());
}

TEST_F(SemanticScorerTest, AHeadThatFitsNoLabelIsReadByTheSentenceModelOnceWidened) {
  // Word vectors and WordNet put "smartphone" far from "phone" and "sprayer" far from "spray
  // bottle"; the sentence model reads them as people do, and only after a scan found nothing.
  const NodeText phone = node("phone", std::nullopt, std::nullopt);
  const NodeText headphones = node("headphones", std::nullopt, std::nullopt);
  const Query query = parse("where is the smartphone");
  const auto phrase = scorer_->prepare(query.subject);
  EXPECT_LT(phrase->score(phone, 0), scorer_->match_threshold());
  ASSERT_TRUE(phrase->widen());
  EXPECT_GE(phrase->score(phone, 0), scorer_->match_threshold());
  EXPECT_LT(phrase->score(headphones, 0), scorer_->match_threshold());
  EXPECT_FALSE(phrase->widen()) << "once only";

  const Query sprayer = parse("where is the sprayer");
  const auto wide = scorer_->prepare(sprayer.subject);
  ASSERT_TRUE(wide->widen());
  EXPECT_GE(wide->score(node("spray bottle", std::nullopt, std::nullopt), 0),
            scorer_->match_threshold());
  EXPECT_LT(wide->score(node("bottle", std::nullopt, std::nullopt), 0), scorer_->match_threshold());

  // A head that fitted a label has no looser reading: "the hammer" stays a hammer.
  const Query hammer = parse("where is the hammer");
  const auto fitted = scorer_->prepare(hammer.subject);
  EXPECT_GE(fitted->score(node("hammer", std::nullopt, std::nullopt), 0), 0.9);
  EXPECT_FALSE(fitted->widen());
  EXPECT_FALSE(LexicalScorer().prepare(query.subject)->widen());
}

TEST_F(SemanticScorerTest, DetailsAreReadByTheSentenceModel) {
  ASSERT_TRUE(scorer_->description_model());
  const auto embed = [&](const std::string& text) {
    return models_->sentences()->embed(std::vector<std::string>{text}).front();
  };
  OneVector logo(embed("white coffee mug with a blue logo"));
  OneVector plain(embed("green hardcover cookbook"));
  NodeText mug = node("mug", "white", "ceramic");
  mug.description = "white coffee mug with a blue logo";
  mug.vectors = &logo;
  const double near = score("where is the mug with the blue logo", mug);
  mug.vectors = &plain;
  const double far = score("where is the mug with the blue logo", mug);
  EXPECT_GT(near, far);
  const Query query = parse("where is the mug with the blue logo");
  EXPECT_NE(scorer_->prepare(query.subject)->interpretation().find("sentence model"),
            std::string::npos);
}

}  // namespace
}  // namespace lost3dsg::query
