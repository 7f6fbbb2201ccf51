#include "query/semantic_scorer.h"

#include <algorithm>
#include <functional>
#include <set>
#include <unordered_map>

#include "engine/similarity/lsf.h"

namespace lost3dsg::query {

namespace {

// Calibration of the LSF similarities for questions (measured on tests/golden/query): GloVe
// puts unrelated nouns of one domain at 0.4 to 0.7 ("wood" / "plastic", "cup" / "box" by
// WordNet's two steps 0.7), so term similarities are mapped linearly from [kTermUnrelated, 1] to
// [0, 1]: WordNet synonyms (0.95) and direct hypernyms (0.85: steel is a metal) stay high.
// MiniLM puts unrelated short texts at cosine 0.25 to 0.35 and paraphrases at 0.6 to 0.9
// (docs/embeddings.md): description cosines are mapped from [kUnrelated, kRelated] to [0, 1].
constexpr double kTermUnrelated = 0.5;
constexpr double kUnrelated = 0.3;
constexpr double kRelated = 0.85;
//! A component at least this similar counts as the word having fitted (unmatched words).
constexpr double kFitted = 0.5;
//! The label component when the node's description names the head ("a blue ceramic mug" on a
//! node labelled "cup"): what people call it, if not what the votes settled on.
constexpr double kHeadNamedInDescription = 0.8;
//! The label component when the head is the last word of a longer label ("plate" and "dinner
//! plate"): enough to be counted, and more than the anchor margin below the label itself, so
//! that "on the table" reads as the table, not the coffee table.
constexpr double kHeadOfLabel = 0.88;
//! When the head fits no label, the phrase's sentence similarity to the description stands in
//! for the label at this share ("the gamepad with the worn left thumbstick" and a controller
//! described so): the details say what the thing is.
constexpr double kSentenceForLabel = 0.8;

//! A stored text with its words normalised as query words are ("Scissors" stays "scissors",
//! "mugs" becomes "mug"), for the word-vector and WordNet comparisons.
std::string normalised_text(std::string_view text) {
  std::string out;
  for (const std::string& word : normalised_words(text)) out += (out.empty() ? "" : " ") + word;
  return out;
}

std::string joined(const std::vector<RoledWord>& words, WordRole role, bool normal) {
  std::string out;
  for (const RoledWord& word : words) {
    if (word.role != role) continue;
    out += (out.empty() ? "" : " ") + (normal ? word.normal : word.text);
  }
  return out;
}

double similarity(const LsfComponents::Component& component) {
  return std::clamp(component.similarity.value_or(0.0), 0.0, 1.0);
}

double term_similarity(const LsfComponents::Component& component) {
  return std::clamp((similarity(component) - kTermUnrelated) / (1.0 - kTermUnrelated), 0.0, 1.0);
}

//! Memoised similarity of one phrase part to the distinct texts of the scanned nodes.
template <typename Compare>
class Memo {
 public:
  explicit Memo(Compare compare) : compare_(std::move(compare)) {}
  double operator()(std::string_view text) {
    auto it = cache_.find(text);
    if (it == cache_.end()) it = cache_.emplace(std::string(text), compare_(text)).first;
    return it->second;
  }

 private:
  Compare compare_;
  std::unordered_map<std::string, double, TextHash, std::equal_to<>> cache_;
};

class SemanticPhrase : public PreparedPhrase {
 public:
  SemanticPhrase(const Phrase& phrase, const SimilarityModels& models, const LsfOptions& options)
      : words_(assign_roles(phrase)),
        lexicon_(models.lexicon()),
        encoder_(models.sentences()),
        options_(options),
        head_(encode_term(joined(words_, WordRole::kHead, true), lexicon_)),
        colour_(encode_colour(joined(words_, WordRole::kColour, false), lexicon_)),
        material_(encode_term(joined(words_, WordRole::kMaterial, true), lexicon_)),
        labels_([this](std::string_view text) {
          return term_similarity(
              compare_terms(head_, encode_term(normalised_text(text), lexicon_), options_));
        }),
        colours_([this](std::string_view text) {
          return similarity(compare_colours(colour_, encode_colour(text, lexicon_), options_));
        }),
        materials_([this](std::string_view text) {
          return term_similarity(compare_terms(material_, encode_term(text, lexicon_), options_));
        }) {
    for (const RoledWord& word : words_) {
      has_head_ = has_head_ || word.role == WordRole::kHead;
      if (word.role == WordRole::kHead) head_word_ = word.normal, head_text_ = word.text;
      has_colour_ = has_colour_ || word.role == WordRole::kColour;
      has_material_ = has_material_ || word.role == WordRole::kMaterial;
      details_.push_back(word.role == WordRole::kDetail ? word.normal : std::string());
    }
    has_details_ = std::any_of(words_.begin(), words_.end(),
                               [](const RoledWord& w) { return w.role == WordRole::kDetail; });
    // Details are read by the sentence model, as one text with what they qualify.
    if (has_details_ && encoder_ != nullptr) {
      std::string text;
      for (std::size_t i = 0; i < phrase.words.size(); ++i) {
        if (i == phrase.detail_begin && i > 0) text += " with";
        text += (text.empty() ? "" : " ") + phrase.words[i].text;
      }
      sentence_ = text;
      vector_ = encoder_->embed(std::vector<std::string>{text}).front();
    }
  }

  //! The looser reading of a head that fitted no label (word vectors and WordNet know no
  //! "smartphone" near "phone", no "sprayer" near "spray bottle"): the sentence model compares
  //! the words before "with" ("notebook computer") to each label and name, which it reads as
  //! people do (cosines 0.75 to 0.8 where unrelated labels stay under 0.5).
  bool widen() override {
    if (widened_ || !has_head_ || fitted_head_ || encoder_ == nullptr) return false;
    widened_ = true;
    std::string name;
    for (const RoledWord& word : words_)
      if (!word.after_with) name += (name.empty() ? "" : " ") + word.text;
    name_vector_ = encoder_->embed(std::vector<std::string>{name}).front();
    return true;
  }

  double score(const NodeText& node, double floor) override {
    if (words_.empty()) return 1.0;
    const std::vector<std::string>& label_words = words_of(node.label);
    const bool whole = names_whole_label(words_, label_words) ||
                       (node.name && names_whole_label(words_, words_of(*node.name)));
    double label = has_head_ ? head_score(node, whole) : 0;
    double colour = 0, material = 0;
    if (has_colour_) {
      colour = node.color ? colours_(*node.color) : kUnknownAttribute;
      fitted_colour_ = fitted_colour_ || (node.color && colour >= kFitted);
    }
    if (has_material_) {
      material = node.material ? materials_(*node.material) : kUnknownAttribute;
      fitted_material_ = fitted_material_ || (node.material && material >= kFitted);
    }
    // A whole label takes its words out of the details: "toy cars" has none left for a toy car.
    const bool details = has_details_ && !(whole && details_in(label_words));
    const double weights = (has_head_ ? kHeadWeight : 0) + (has_colour_ ? kColourWeight : 0) +
                           (has_material_ ? kMaterialWeight : 0) + (details ? kDetailWeight : 0);
    double total = kColourWeight * colour + kMaterialWeight * material;
    if (details) {
      const double best_label = vector_.empty() ? label : std::max(label, kSentenceForLabel);
      const double bound = (total + kHeadWeight * best_label + kDetailWeight) / weights;
      if (bound < floor) return bound;
      const double fit = this->details(node);
      if (has_head_ && !vector_.empty()) label = std::max(label, kSentenceForLabel * fit);
      total += kDetailWeight * fit;
    }
    fitted_head_ = fitted_head_ || (has_head_ && label >= kFitted);
    total = (total + kHeadWeight * label) / weights;
    const bool contradicted =
        node.description && check_details(words_, words_of(*node.description)).contradicted > 0;
    return contradicted ? total * kContradictedDetail : total;
  }

  bool contradicts(const NodeText& node) override {
    return (has_colour_ && node.color && colours_(*node.color) < kFitted) ||
           (has_material_ && node.material && materials_(*node.material) < kFitted);
  }

  std::vector<UnmatchedWord> unmatched() const override {
    std::vector<UnmatchedWord> out;
    std::set<std::string> seen;
    for (std::size_t i = 0; i < words_.size(); ++i) {
      const RoledWord& word = words_[i];
      const bool fitted = word.role == WordRole::kHead     ? fitted_head_
                          : word.role == WordRole::kColour ? fitted_colour_
                          : word.role == WordRole::kMaterial
                              ? fitted_material_
                              : !vector_.empty() || fitted_details_.count(i) > 0;
      if (!fitted && seen.insert(word.text).second) out.push_back({word.text, {}});
    }
    return out;
  }

  std::string interpretation() const override {
    std::string out;
    const auto part = [&](const char* title, const std::string& text) {
      if (text.empty()) return;
      out += (out.empty() ? "" : "; ") + std::string(title) + ": " + text;
    };
    part("label", joined(words_, WordRole::kHead, true));
    part("colour", joined(words_, WordRole::kColour, false));
    part("material", joined(words_, WordRole::kMaterial, true));
    part(vector_.empty() ? "details" : "details (sentence model)",
         vector_.empty() ? joined(words_, WordRole::kDetail, true) : sentence_);
    return out.empty() ? "(any)" : out;
  }

 private:
  //! The label component: the head against the label and name by word vectors and WordNet,
  //! 1 for a label the phrase names in full, kHeadNamedInDescription when only the description
  //! names the head.
  double head_score(const NodeText& node, bool whole) {
    if (whole) return 1.0;
    double label = labels_(node.label);
    if (node.name) label = std::max(label, labels_(*node.name));
    if (widened_) {
      label = std::max(label, read_label(node.label));
      if (node.name) label = std::max(label, read_label(*node.name));
    }
    // A "dinner plate" is a plate; a misspelt head still names its label.
    for (const std::vector<std::string>* words :
         {&words_of(node.label), node.name ? &words_of(*node.name) : nullptr}) {
      if (words == nullptr || words->empty()) continue;
      if (words->back() == head_word_) label = std::max(label, kHeadOfLabel);
      label =
          std::max({label, spelling_score(head_word_, *words), spelling_score(head_text_, *words)});
    }
    if (node.description) {
      const std::vector<std::string>& description = words_of(*node.description);
      if (std::find(description.begin(), description.end(), head_word_) != description.end())
        label = std::max(label, kHeadNamedInDescription);
    }
    return label;
  }

  //! The sentence model's reading of `label` against the name of a widened phrase.
  double read_label(std::string_view label) {
    auto it = label_vectors_.find(label);
    if (it == label_vectors_.end())
      it = label_vectors_
               .emplace(std::string(label),
                        encoder_->embed(std::vector<std::string>{std::string(label)}).front())
               .first;
    return related(similarity(compare_descriptions(name_vector_, it->second, options_)));
  }

  //! A sentence cosine mapped from [kUnrelated, kRelated] to [0, 1].
  static double related(double cosine) {
    return std::clamp((cosine - kUnrelated) / (kRelated - kUnrelated), 0.0, 1.0);
  }

  //! Whether every detail word of the phrase stands before "with" and in `label_words`.
  bool details_in(const std::vector<std::string>& label_words) const {
    return std::all_of(words_.begin(), words_.end(), [&](const RoledWord& word) {
      return word.role != WordRole::kDetail ||
             (!word.after_with &&
              std::find(label_words.begin(), label_words.end(), word.normal) != label_words.end());
    });
  }

  //! The normalised words of a stored text, tokenised once per query.
  const std::vector<std::string>& words_of(std::string_view text) {
    auto it = tokenised_.find(text);
    if (it == tokenised_.end())
      it = tokenised_.emplace(std::string(text), normalised_words(text)).first;
    return it->second;
  }

  //! The details component: the sentence model's cosine to the node's description embedding,
  //! else (no model, no embedding) the share of detail words in the description.
  double details(const NodeText& node) {
    if (!vector_.empty() && node.vectors != nullptr) {
      const std::span<const float> stored = node.vectors->find(node.id);
      if (stored.size() == vector_.size()) {
        return related(similarity(compare_descriptions(vector_, stored, options_)));
      }
      if (stored.empty() && !node.description) return kUnknownAttribute;
    }
    if (!node.description) return kUnknownAttribute;
    std::string description;
    for (char c : *node.description)
      description += static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
    std::size_t found = 0, count = 0;
    for (std::size_t i = 0; i < details_.size(); ++i) {
      if (details_[i].empty()) continue;
      ++count;
      if (description.find(details_[i]) != std::string::npos) {
        ++found;
        fitted_details_.insert(i);
      }
    }
    return count == 0 ? 0.0 : static_cast<double>(found) / static_cast<double>(count);
  }

  std::vector<RoledWord> words_;
  Lexicon lexicon_;
  SentenceEncoder* encoder_;  //!< null without a sentence model
  LsfOptions options_;
  TermAttribute head_;
  ColourAttribute colour_;
  TermAttribute material_;
  Memo<std::function<double(std::string_view)>> labels_, colours_, materials_;
  std::vector<std::string> details_;  //!< normalised detail words by position, "" for others
  std::string head_word_;             //!< the head, normalised ("" when none)
  std::string head_text_;             //!< the head as typed: a misspelling may lose its plural
  std::unordered_map<std::string, std::vector<std::string>, TextHash, std::equal_to<>> tokenised_;
  bool has_head_ = false, has_colour_ = false, has_material_ = false, has_details_ = false;
  std::string sentence_;
  std::vector<float> vector_;
  bool widened_ = false;
  std::vector<float> name_vector_;  //!< the words before "with", once widened
  std::unordered_map<std::string, std::vector<float>, TextHash, std::equal_to<>> label_vectors_;
  bool fitted_head_ = false, fitted_colour_ = false, fitted_material_ = false;
  std::set<std::size_t> fitted_details_;
};

}  // namespace

SemanticScorer::SemanticScorer(SimilarityModels models, LsfOptions options)
    : models_(std::move(models)), options_(options) {}

std::unique_ptr<PreparedPhrase> SemanticScorer::prepare(const Phrase& phrase) const {
  return std::make_unique<SemanticPhrase>(phrase, models_, options_);
}

std::optional<std::string> SemanticScorer::description_model() const {
  if (models_.sentences() == nullptr) return std::nullopt;
  return models_.sentences()->model_id();
}

}  // namespace lost3dsg::query
