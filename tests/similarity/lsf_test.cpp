// tests/similarity/lsf_test.cpp: the LSF's weights, renormalisation and profiles on hand-made
// vectors; WordNet knowledge; and, when the model is installed, the measurement that chose our
// default for label and material similarity (docs/similarity.md).
#include "engine/similarity/lsf.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "engine/similarity/word_vectors.h"
#include "engine/similarity/wordnet.h"

namespace lost3dsg {
namespace {

using ::testing::ElementsAre;

std::vector<float> unit(std::vector<float> v) {
  double n = 0;
  for (float x : v) n += x * x;
  for (float& x : v) x = static_cast<float>(x / std::sqrt(n));
  return v;
}

TermAttribute term(std::string text, std::vector<float> vector) {
  TermAttribute t;
  t.text = std::move(text);
  t.unit = vector.empty() ? vector : unit(std::move(vector));
  t.state = is_missing_attribute(t.text) ? AttributeState::missing
            : t.unit.empty()             ? AttributeState::out_of_vocabulary
                                         : AttributeState::present;
  return t;
}

ColourAttribute colour(std::string text) { return encode_colour(text, Lexicon{}); }

// Two objects with every attribute present and known component similarities:
// label 0.6, colour 1 (both red), material 0.8, description 0.5.
struct Pair {
  std::vector<float> description_a = {1, 0};
  std::vector<float> description_b = {0.5f, std::sqrt(0.75f)};
  LsfAttributes a{term("mug", {1, 0, 0}), colour("red"), term("wood", {1, 0}), description_a};
  LsfAttributes b{term("cup", {0.6f, 0.8f, 0}), colour("red"), term("timber", {0.8f, 0.6f}),
                  description_b};
};

TEST(LsfTest, PaperWeightsAndProfile) {
  const LsfWeights paper = LsfWeights::paper();
  EXPECT_DOUBLE_EQ(paper.label, 0.15);
  EXPECT_DOUBLE_EQ(paper.colour, 0.30);
  EXPECT_DOUBLE_EQ(paper.material, 0.15);
  EXPECT_DOUBLE_EQ(paper.description, 0.40);
  EXPECT_DOUBLE_EQ(LsfWeights::paper_code().label, 0.05);
  EXPECT_DOUBLE_EQ(LsfWeights::paper_code().description, 0.50);
  const LsfOptions options = LsfOptions::paper();
  EXPECT_FALSE(options.lexical_knowledge);
  EXPECT_FALSE(options.missing_drops_out);
  EXPECT_FALSE(options.out_of_vocabulary_drops_out);
  EXPECT_TRUE(options.colour_word_fallback);
  EXPECT_EQ(options.colour_metric, ColourMetric::rgb_euclidean);
}

TEST(LsfTest, WeightedSumWhenEverythingIsPresent) {
  const Pair p;
  for (const LsfOptions& options : {LsfOptions::ours(), LsfOptions::paper()}) {
    const LsfComponents c = lsf(p.a, p.b, options);
    EXPECT_NEAR(*c[LsfPart::label].similarity, 0.6, 1e-6);
    EXPECT_NEAR(*c[LsfPart::colour].similarity, 1.0, 1e-12);
    EXPECT_NEAR(*c[LsfPart::material].similarity, 0.8, 1e-6);
    EXPECT_NEAR(*c[LsfPart::description].similarity, 0.5, 1e-6);
    EXPECT_NEAR(*c.total, 0.15 * 0.6 + 0.30 * 1 + 0.15 * 0.8 + 0.40 * 0.5, 1e-6);
    EXPECT_DOUBLE_EQ(c[LsfPart::colour].weight, 0.30);
    EXPECT_TRUE(c.dropped().empty());
  }
}

TEST(LsfTest, MissingAttributesDropOutAndTheRestIsRenormalised) {
  Pair p;
  p.b.material = term("unknown", {0.8f, 0.6f});  // "unknown" has a word vector, yet means nothing
  p.b.description = {};
  const LsfComponents c = lsf(p.a, p.b, LsfOptions::ours());
  EXPECT_THAT(c.dropped(), ElementsAre(LsfPart::material, LsfPart::description));
  EXPECT_EQ(c[LsfPart::material].state, AttributeState::missing);
  EXPECT_EQ(c[LsfPart::description].state, AttributeState::missing);
  EXPECT_DOUBLE_EQ(c[LsfPart::material].weight, 0);
  EXPECT_NEAR(c[LsfPart::label].weight, 0.15 / 0.45, 1e-12);
  EXPECT_NEAR(c[LsfPart::colour].weight, 0.30 / 0.45, 1e-12);
  EXPECT_NEAR(*c.total, (0.15 * 0.6 + 0.30 * 1) / 0.45, 1e-6);
}

TEST(LsfTest, UnknownEverywhereIsNoEvidenceNotAMatch) {
  const LsfAttributes unknown{
      term("unknown", {1, 1}), colour("unknown"), term("Unknown", {1, 1}), {}};
  const LsfAttributes empty{term("", {}), colour(""), term("n/a", {}), {}};
  for (const LsfAttributes* other : {&unknown, &empty}) {
    const LsfComponents c = lsf(unknown, *other, LsfOptions::ours());
    EXPECT_FALSE(c.total) << "no evidence, neither 0 nor 1";
    EXPECT_EQ(c.dropped().size(), 4u);
  }
  // One real attribute decides alone, whatever the other three say.
  LsfAttributes red = unknown;
  red.colour = colour("red");
  LsfAttributes blue = unknown;
  blue.colour = colour("blue");
  EXPECT_NEAR(*lsf(red, blue, LsfOptions::ours()).total,
              *compare_colours(red.colour, blue.colour, LsfOptions::ours()).similarity, 1e-12);
  EXPECT_LT(*lsf(red, blue, LsfOptions::ours()).total, 0.5);
}

TEST(LsfTest, PaperProfileReproducesTheUnknownMatchesUnknownFlaw) {
  const LsfAttributes unknown{
      term("unknown", {1, 1}), colour("unknown"), term("unknown", {1, 1}), {}};
  const LsfComponents c = lsf(unknown, unknown, LsfOptions::paper());
  ASSERT_TRUE(c.total);
  // Identical strings score 1; the absent description scores 0 with its weight kept.
  EXPECT_NEAR(*c.total, 0.15 + 0.30 + 0.15, 1e-12);
  EXPECT_DOUBLE_EQ(*c[LsfPart::description].similarity, 0.0);
  EXPECT_EQ(c[LsfPart::description].state, AttributeState::missing);
}

TEST(LsfTest, OutOfVocabularyDropsOutInOursAndScoresZeroInThePaper) {
  Pair p;
  p.b.label = term("zorbex", {});
  const LsfComponents ours = lsf(p.a, p.b, LsfOptions::ours());
  EXPECT_FALSE(ours[LsfPart::label].similarity);
  EXPECT_EQ(ours[LsfPart::label].state, AttributeState::out_of_vocabulary);
  const LsfComponents paper = lsf(p.a, p.b, LsfOptions::paper());
  EXPECT_DOUBLE_EQ(*paper[LsfPart::label].similarity, 0.0);
  EXPECT_NEAR(*paper.total, 0.30 * 1 + 0.15 * 0.8 + 0.40 * 0.5, 1e-6);
  // Identical strings agree even when out of vocabulary.
  EXPECT_DOUBLE_EQ(*compare_terms(p.b.label, p.b.label, LsfOptions::ours()).similarity, 1.0);
}

TEST(LsfTest, CosineIsClampedAtZeroAndDescriptionsMustShareADimension) {
  const TermAttribute up = term("up", {0, 1});
  const TermAttribute down = term("down", {0, -1});
  EXPECT_DOUBLE_EQ(*compare_terms(up, down, LsfOptions::ours()).similarity, 0.0);
  const std::vector<float> x = {1, 0}, minus_x = {-1, 0}, three = {1, 0, 0};
  EXPECT_DOUBLE_EQ(*compare_descriptions(x, minus_x, LsfOptions::ours()).similarity, 0.0);
  EXPECT_DOUBLE_EQ(*compare_descriptions(x, minus_x, LsfOptions::paper()).similarity, -1.0);
  EXPECT_THROW(compare_descriptions(x, three, LsfOptions::ours()), std::invalid_argument);
  const std::vector<float> zero = {0, 0};
  EXPECT_FALSE(compare_descriptions(x, zero, LsfOptions::ours()).similarity);
}

TEST(LsfTest, ZeroWeightsLeaveTheTotal) {
  const Pair p;
  LsfOptions colour_only;
  colour_only.weights = {0, 1, 0, 0};
  const LsfComponents c = lsf(p.a, p.b, colour_only);
  EXPECT_DOUBLE_EQ(*c.total, 1.0);
  EXPECT_NEAR(*c[LsfPart::label].similarity, 0.6, 1e-6);  // still reported, for ablation
  EXPECT_DOUBLE_EQ(c[LsfPart::label].weight, 0);
  LsfOptions nothing;
  nothing.weights = {0, 0, 0, 0};
  EXPECT_FALSE(lsf(p.a, p.b, nothing).total);
}

TEST(LsfTest, ColourNamesOutsideTheTableFallBackToWordVectors) {
  ColourAttribute rouge = colour("rouge");
  ColourAttribute ruby = colour("rubyish-ness");
  EXPECT_TRUE(rouge.colours.size() == 1);  // "rouge" is an XKCD name
  EXPECT_TRUE(ruby.colours.empty());
  ruby.unit = unit({1, 0});
  ColourAttribute vermilion_word = colour("vermillionish-ness");
  vermilion_word.unit = unit({1, 1});
  EXPECT_NEAR(*compare_colours(ruby, vermilion_word, LsfOptions::ours()).similarity, std::sqrt(0.5),
              1e-6);
  LsfOptions no_fallback;
  no_fallback.colour_word_fallback = false;
  EXPECT_FALSE(compare_colours(ruby, vermilion_word, no_fallback).similarity);
}

TEST(LsfTest, MissingAttributeWords) {
  for (const char* text : {"", "  ", "unknown", "Unknown color", "N/A", "none", "null", "?",
                           "not visible", "unclear"}) {
    EXPECT_TRUE(is_missing_attribute(text)) << text;
  }
  for (const char* text : {"mug", "nothing special", "red", "unknown-brand mug", "nonee"}) {
    EXPECT_FALSE(is_missing_attribute(text)) << text;
  }
}

// ---------------------------------------------------------------------------------------------
// WordNet (Debian wordnet-base); skipped when it is not installed.

class WordNetTest : public ::testing::Test {
 protected:
  void SetUp() override {
    wordnet_ = WordNet::shared_default();
    if (wordnet_ == nullptr) GTEST_SKIP() << "WordNet not installed in " << WordNet::default_dir();
  }
  LexicalRelation relation(std::string_view a, std::string_view b) const {
    return lexical_relation(wordnet_->term(a), wordnet_->term(b));
  }
  const WordNet* wordnet_ = nullptr;
};

TEST_F(WordNetTest, MorphologyFindsTheBaseNoun) {
  EXPECT_EQ(wordnet_->term("wooden").lemma, "wood");
  EXPECT_EQ(wordnet_->term("Metallic").lemma, "metal");
  EXPECT_EQ(wordnet_->term("golden").lemma, "gold");
  EXPECT_EQ(wordnet_->term("glassy").lemma, "glass");
  EXPECT_EQ(wordnet_->term("woollen").lemma, "wool");
  EXPECT_EQ(wordnet_->term("stony").lemma, "stone");
  EXPECT_EQ(wordnet_->term("cups").lemma, "cup");
  EXPECT_EQ(wordnet_->term("knives").lemma, "knife");
  EXPECT_EQ(wordnet_->term("plastic").lemma, "plastic");
  EXPECT_EQ(wordnet_->term("linen").lemma, "linen");
  EXPECT_EQ(wordnet_->term("trash can").lemma, "trash_can");
  EXPECT_FALSE(wordnet_->term("zorbex").known());
  EXPECT_FALSE(wordnet_->term("").known());
}

TEST_F(WordNetTest, RelationsOfPhysicalSenses) {
  EXPECT_EQ(relation("sofa", "couch"), LexicalRelation::synonym);
  // Their only shared sense is the drumstick, untagged for "hammer": the carpenter's mallet is
  // a kind of hammer.
  EXPECT_EQ(relation("hammer", "mallet"), LexicalRelation::hypernym);
  // "phone" as an earphone is an untagged third sense (#17: "how many phones" counted headphones).
  EXPECT_EQ(relation("phone", "headphones"), LexicalRelation::minor_synonym);
  EXPECT_EQ(relation("torch", "flashlight"), LexicalRelation::minor_synonym);
  EXPECT_EQ(relation("phone", "telephone"), LexicalRelation::synonym);
  EXPECT_EQ(relation("wooden", "wood"), LexicalRelation::same_lemma);
  EXPECT_EQ(relation("sneaker", "shoe"), LexicalRelation::hypernym);
  EXPECT_EQ(relation("steel", "metal"), LexicalRelation::hypernym);
  EXPECT_EQ(relation("pen", "pencil"), LexicalRelation::two_steps);
  EXPECT_EQ(relation("mug", "hammer"), LexicalRelation::none);
  // "mug" and "pan" are both slang for a face (noun.body): not a physical link.
  EXPECT_EQ(relation("mug", "pan"), LexicalRelation::none);
}

TEST_F(WordNetTest, AnyBytesAreSafe) {
  for (const char* text : {"\xff\xfe", "a", "'", "__", "-", "zzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzz",
                           "  licence", "00001740"}) {
    EXPECT_NO_THROW(wordnet_->term(text)) << text;
  }
  EXPECT_FALSE(WordNet::open("/nonexistent"));
}

// ---------------------------------------------------------------------------------------------
// The measurement behind the default (docs/similarity.md): ranking quality of label and material
// similarity, word vectors alone (the paper) vs word vectors + WordNet (ours).

struct LabelledPair {
  const char* a;
  const char* b;
  char kind;  //!< 'S' the same thing named differently, 'C' same category, 'U' unrelated
};

const LabelledPair kLabelPairs[] = {
    {"mug", "cup", 'S'},
    {"sofa", "couch", 'S'},
    {"hammer", "mallet", 'S'},
    {"trash can", "garbage can", 'S'},
    {"trash can", "bin", 'S'},
    {"tv", "television", 'S'},
    {"phone", "telephone", 'S'},
    {"mobile phone", "smartphone", 'S'},
    {"laptop", "notebook computer", 'S'},
    {"rug", "carpet", 'S'},
    {"fridge", "refrigerator", 'S'},
    {"pillow", "cushion", 'S'},
    {"cupboard", "cabinet", 'S'},
    {"sneaker", "shoe", 'S'},
    {"backpack", "bag", 'S'},
    {"carton", "box", 'S'},
    {"jacket", "coat", 'S'},
    {"monitor", "screen", 'S'},
    {"glass", "tumbler", 'S'},
    {"armchair", "chair", 'S'},
    {"cup", "bowl", 'C'},
    {"chair", "table", 'C'},
    {"knife", "fork", 'C'},
    {"pen", "pencil", 'C'},
    {"keyboard", "mouse", 'C'},
    {"banana", "apple", 'C'},
    {"sofa", "chair", 'C'},
    {"laptop", "tablet", 'C'},
    {"spoon", "fork", 'C'},
    {"mug", "glass", 'C'},
    {"shoe", "sock", 'C'},
    {"plate", "bowl", 'C'},
    {"mug", "hammer", 'U'},
    {"banana", "hammer", 'U'},
    {"mug", "banana", 'U'},
    {"sofa", "pen", 'U'},
    {"chair", "banana", 'U'},
    {"bottle", "keyboard", 'U'},
    {"book", "knife", 'U'},
    {"lamp", "shoe", 'U'},
    {"phone", "plant", 'U'},
    {"cup", "shoe", 'U'},
    {"remote control", "banana", 'U'},
    {"pillow", "hammer", 'U'},
    {"kettle", "backpack", 'U'},
    {"monitor", "sock", 'U'},
    {"scissors", "sofa", 'U'},
    {"plate", "laptop", 'U'},
    {"towel", "keyboard", 'U'},
    {"fridge", "pen", 'U'},
    {"rug", "bottle", 'U'},
    {"mug", "pan", 'U'},
};

const LabelledPair kMaterialPairs[] = {
    {"wooden", "wood", 'S'},        {"steel", "metal", 'S'},     {"metallic", "metal", 'S'},
    {"golden", "gold", 'S'},        {"glassy", "glass", 'S'},    {"ceramic", "porcelain", 'S'},
    {"fabric", "cloth", 'S'},       {"fabric", "textile", 'S'},  {"stainless steel", "steel", 'S'},
    {"aluminium", "aluminum", 'S'}, {"woolen", "wool", 'S'},     {"iron", "metal", 'S'},
    {"wool", "cotton", 'C'},        {"plastic", "rubber", 'C'},  {"glass", "ceramic", 'C'},
    {"copper", "brass", 'C'},       {"cardboard", "paper", 'C'}, {"leather", "fabric", 'C'},
    {"plastic", "wood", 'U'},       {"glass", "fabric", 'U'},    {"metal", "paper", 'U'},
    {"leather", "glass", 'U'},      {"ceramic", "cotton", 'U'},  {"stone", "fabric", 'U'},
    {"steel", "cotton", 'U'},       {"paper", "glass", 'U'},     {"wooden", "glass", 'U'},
    {"rubber", "ceramic", 'U'},
};

// Probability that a random pair of `positive` scores above a random pair of `negative` (ties 1/2).
double auc(const std::vector<double>& positive, const std::vector<double>& negative) {
  double wins = 0;
  for (double p : positive) {
    for (double n : negative) wins += p > n ? 1 : p == n ? 0.5 : 0;
  }
  return wins / static_cast<double>(positive.size() * negative.size());
}

struct Ranking {
  double same_vs_unrelated;
  double related_vs_unrelated;  //!< same or same category vs unrelated
  double same_vs_category;
};

class RealLsfTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (std::filesystem::exists(WordVectors::default_path())) {
      vectors_ = &WordVectors::shared_default();
    }
  }
  void SetUp() override {
    if (vectors_ == nullptr) GTEST_SKIP() << WordVectors::default_path() << " not installed";
    if (WordNet::shared_default() == nullptr) GTEST_SKIP() << "WordNet not installed";
  }
  static Lexicon lexicon() { return {vectors_, WordNet::shared_default()}; }
  static double term_similarity(std::string_view a, std::string_view b, const LsfOptions& o) {
    return compare_terms(encode_term(a, lexicon()), encode_term(b, lexicon()), o)
        .similarity.value_or(0);
  }
  template <std::size_t N>
  static Ranking ranking(const LabelledPair (&pairs)[N], const LsfOptions& options) {
    std::vector<double> same, category, unrelated;
    for (const LabelledPair& p : pairs) {
      const double s = term_similarity(p.a, p.b, options);
      (p.kind == 'S' ? same : p.kind == 'C' ? category : unrelated).push_back(s);
    }
    std::vector<double> related = same;
    related.insert(related.end(), category.begin(), category.end());
    return {auc(same, unrelated), auc(related, unrelated), auc(same, category)};
  }
  static inline const WordVectors* vectors_ = nullptr;
};

TEST_F(RealLsfTest, OurDefaultRanksRelatedLabelsAboveUnrelated) {
  const LsfOptions ours = LsfOptions::ours();
  EXPECT_GT(term_similarity("mug", "cup", ours), term_similarity("mug", "hammer", ours));
  EXPECT_GT(term_similarity("sofa", "couch", ours), term_similarity("sofa", "chair", ours));
  EXPECT_DOUBLE_EQ(term_similarity("wooden", "wood", ours), 1.0);
  EXPECT_LT(term_similarity("wooden", "wood", LsfOptions::paper()), 0.9);
  EXPECT_DOUBLE_EQ(term_similarity("Mug", "mug", LsfOptions::paper()), 1.0);
}

TEST_F(RealLsfTest, WordNetImprovesRankingOverWordVectorsAlone) {
  const LsfOptions vectors_alone = LsfOptions::paper();
  const LsfOptions ours = LsfOptions::ours();
  const Ranking labels_paper = ranking(kLabelPairs, vectors_alone);
  const Ranking labels_ours = ranking(kLabelPairs, ours);
  const Ranking materials_paper = ranking(kMaterialPairs, vectors_alone);
  const Ranking materials_ours = ranking(kMaterialPairs, ours);
  auto print = [](const char* what, const Ranking& r) {
    std::printf("  %-34s AUC same>unrelated %.3f  related>unrelated %.3f  same>category %.3f\n",
                what, r.same_vs_unrelated, r.related_vs_unrelated, r.same_vs_category);
  };
  print("labels, word vectors (paper)", labels_paper);
  print("labels, vectors + WordNet (ours)", labels_ours);
  print("materials, word vectors (paper)", materials_paper);
  print("materials, vectors + WordNet (ours)", materials_ours);
  EXPECT_GT(labels_ours.same_vs_unrelated, labels_paper.same_vs_unrelated);
  EXPECT_GT(labels_ours.same_vs_category, labels_paper.same_vs_category);
  EXPECT_GT(materials_ours.same_vs_unrelated, materials_paper.same_vs_unrelated);
  EXPECT_GE(labels_ours.related_vs_unrelated, labels_paper.related_vs_unrelated);
}

TEST_F(RealLsfTest, EncodedAttributesFromText) {
  const std::vector<float> description = {0.6f, 0.8f};
  const LsfAttributes a =
      encode_attributes("coffee mug", "dark red", "ceramic", description, lexicon());
  const LsfAttributes b = encode_attributes("cup", "crimson", "porcelain", description, lexicon());
  const LsfAttributes c = encode_attributes("hammer", "yellow", "steel", description, lexicon());
  EXPECT_EQ(a.label.state, AttributeState::present);
  EXPECT_EQ(a.colour.colours.size(), 1u);
  EXPECT_GT(*lsf(a, b, LsfOptions::ours()).total, *lsf(a, c, LsfOptions::ours()).total);
  const LsfAttributes garbage =
      encode_attributes("\xe6\x9d\xaf\xe5\xad\x90 qxzq", "\x01\x02", "", description, lexicon());
  EXPECT_EQ(garbage.label.state, AttributeState::out_of_vocabulary);
  EXPECT_EQ(garbage.material.state, AttributeState::missing);
  const LsfComponents g = lsf(garbage, a, LsfOptions::ours());
  EXPECT_FALSE(g[LsfPart::label].similarity);
  EXPECT_TRUE(g.total);  // the description still speaks
}

TEST_F(RealLsfTest, MemoEncodesEachTextOnceAndAsEncodeDoes) {
  AttributeMemo memo(lexicon());
  const TermAttribute& mug = memo.term("Coffee Mug");
  EXPECT_EQ(&mug, &memo.term("Coffee Mug"));
  const TermAttribute direct = encode_term("Coffee Mug", lexicon());
  EXPECT_EQ(mug.text, direct.text);
  EXPECT_EQ(mug.state, direct.state);
  EXPECT_EQ(mug.unit, direct.unit);
  EXPECT_EQ(*compare_terms(mug, memo.term("cup"), LsfOptions::ours()).similarity,
            *compare_terms(direct, encode_term("cup", lexicon()), LsfOptions::ours()).similarity);
  const ColourAttribute& red = memo.colour("dark red");
  EXPECT_EQ(&red, &memo.colour("dark red"));
  EXPECT_EQ(red.colours.size(), encode_colour("dark red", lexicon()).colours.size());
  EXPECT_EQ(memo.term("unknown").state, AttributeState::missing);
}

}  // namespace
}  // namespace lost3dsg
