// What the phrase scorers understand of questions as operators type them (issue #17): plurals
// and plural-only nouns, multi-word names, numbers and codes inside a phrase, synonyms and
// descriptions that name the thing, details that tell look-alikes apart. Every case runs on the
// lexical scorer and, when the offline models are installed, on the semantic scorer too.
#include <gtest/gtest.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "query/parser.h"
#include "query/semantic_scorer.h"
#include "tests/support/installed_models.h"

namespace lost3dsg::query {
namespace {

//! A node as the scorers read it; the texts live in the struct.
struct TestNode {
  std::string label;
  std::optional<std::string> color, material, description;
  std::unique_ptr<DescriptionVectors> vectors;

  NodeText text() const {
    NodeText out;
    out.label = label;
    if (color) out.color = *color;
    if (material) out.material = *material;
    if (description) out.description = *description;
    out.vectors = vectors.get();
    return out;
  }
};

using testing::OneVector;

class Understanding : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    models_ = testing::installed_models(skipped_);
    if (GetParam() == "lexical") {
      scorer_ = std::make_unique<LexicalScorer>();
      return;
    }
    if (models_ == nullptr) GTEST_SKIP() << "models not installed: " << skipped_;
    scorer_ = std::make_unique<SemanticScorer>(*models_);
  }

  bool semantic() const { return GetParam() == "semantic"; }

  TestNode node(std::string label, std::optional<std::string> color = std::nullopt,
                std::optional<std::string> material = std::nullopt,
                std::optional<std::string> description = std::nullopt) const {
    TestNode out{std::move(label), std::move(color), std::move(material), std::move(description),
                 nullptr};
    if (out.description && models_ != nullptr && semantic())
      out.vectors = std::make_unique<OneVector>(
          models_->sentences()->embed(std::vector<std::string>{*out.description}).front());
    return out;
  }

  double score(const std::string& query, const TestNode& node) const {
    const Query parsed = parse(query);
    return scorer_->prepare(parsed.subject)->score(node.text(), 0);
  }

  double counted() const { return scorer_->count_threshold(); }
  double candidate() const { return scorer_->match_threshold(); }

  const SimilarityModels* models_ = nullptr;
  std::string skipped_;
  std::unique_ptr<PhraseScorer> scorer_;
};

INSTANTIATE_TEST_SUITE_P(Scorers, Understanding, ::testing::Values("lexical", "semantic"),
                         [](const auto& info) { return info.param; });

TEST_P(Understanding, PluralsAndPluralOnlyNounsFindTheirNodes) {
  for (const char* label : {"scissors", "pliers", "sunglasses", "tongs", "glasses"}) {
    EXPECT_GE(score(std::string("where are the ") + label, node(label)), counted()) << label;
    EXPECT_GE(score(std::string("how many ") + label + " are there", node(label)), counted())
        << label;
  }
  EXPECT_GE(score("where are the mugs", node("mug")), counted());
  EXPECT_GE(score("where is the mug", node("mugs")), counted());
}

TEST_P(Understanding, APhraseContainingTheWholeLabelMatchesIt) {
  EXPECT_GE(score("how many plant pots are there", node("plant pot")), counted());
  EXPECT_GE(score("where are the toy cars", node("toy car")), counted());
  EXPECT_GE(score("where is the beige tape roll", node("tape roll", "beige")), counted());
  EXPECT_GE(score("where is the spray bottle", node("spray bottle")), counted());
  // At least as well as the label alone, and better than the label's last word alone.
  EXPECT_GE(score("where is the spray bottle", node("spray bottle")),
            score("where is the bottle", node("spray bottle")));
  EXPECT_GT(score("where is the spray bottle", node("spray bottle")),
            score("where is the spray bottle", node("bottle")));
  EXPECT_GT(score("where is the remote control", node("remote control")),
            score("where is the remote control", node("controller")));
}

TEST_P(Understanding, MisspeltAndRunTogetherHeadsStillNameTheirLabels) {
  EXPECT_GE(score("where is the scisors", node("scissors")), candidate());
  EXPECT_GE(score("where is the flashligth", node("flashlight")), candidate());
  EXPECT_GE(score("where is the lunchbox", node("lunch box")), counted());
  EXPECT_LT(score("where is the hat", node("cat")), candidate()) << "short words: no guessing";
  EXPECT_GE(score("how many glasses are there", node("glass")), candidate());
  // The head of a longer label names it (the lexical scorer: as well as the label itself).
  EXPECT_GE(score("where is the plate", node("dinner plate")), candidate());
  if (semantic()) {
    EXPECT_GT(score("where is the plate", node("plate")),
              score("where is the plate", node("dinner plate")));
  }
}

TEST_P(Understanding, NumbersAndCodesInsideAPhraseAreDetails) {
  const TestNode lab3 = node("stapler", "black", "metal", "black stapler with a LAB 3 label");
  const TestNode lab7 = node("stapler", "black", "metal", "black stapler with a LAB 7 label");
  const std::string query = "where is the stapler with the LAB 3 label";
  EXPECT_GE(score(query, lab3), candidate());
  EXPECT_GT(score(query, lab3), score(query, lab7));
}

TEST_P(Understanding, ADescriptionThatNamesTheThingIsASynonym) {
  const TestNode cup = node("cup", "blue", "ceramic", "a blue ceramic mug with a blue logo");
  EXPECT_GE(score("where was the blue mug", cup), candidate());
  EXPECT_GT(score("where was the blue mug", cup),
            score("where was the blue mug", node("bowl", "blue", "ceramic", "a blue bowl")));
  if (!semantic()) return;
  const TestNode controller =
      node("controller", "black", "plastic", "black game controller with a worn left thumbstick");
  EXPECT_GE(score("where is the gamepad with the worn left thumbstick", controller), candidate());
}

TEST_P(Understanding, AContradictedDetailCostsMoreThanAnExactLabelGains) {
  const TestNode blue_cap =
      node("bottle", "clear", "plastic", "clear plastic water bottle with a blue cap");
  const TestNode green_cap =
      node("water bottle", "transparent", "plastic", "transparent bottle, green screw cap");
  const std::string query = "where is the bottle with the green cap";
  EXPECT_GT(score(query, green_cap), score(query, blue_cap));
  const TestNode green_confirmed =
      node("bottle", "clear", "plastic", "clear plastic water bottle with a green cap");
  EXPECT_GT(score(query, green_confirmed), score(query, blue_cap));
}

TEST_P(Understanding, ListsKeepOnlyNodesThatHaveTheStatedColour) {
  const Query query = parse("show me the red mugs");
  const auto phrase = scorer_->prepare(query.subject);
  EXPECT_FALSE(phrase->contradicts(node("mug", "red", "ceramic").text()));
  EXPECT_FALSE(phrase->contradicts(node("mug", std::nullopt, "ceramic").text()));
  EXPECT_TRUE(phrase->contradicts(node("mug", "blue", "ceramic").text()));
  EXPECT_TRUE(phrase->contradicts(node("mug", "white", "ceramic").text()));
}

}  // namespace
}  // namespace lost3dsg::query
