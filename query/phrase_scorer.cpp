#include "query/phrase_scorer.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <set>
#include <stdexcept>
#include <unordered_map>
#include <utility>

#include "query/parser.h"
#include "query/semantic_scorer.h"

namespace lost3dsg::query {

namespace {

// Curated, small on purpose: a word here is read as a colour or material of the thing, not as
// part of its name. Gold and silver are both; they are read as colours.
constexpr std::string_view kColourWords[] = {
    "red",     "green",     "blue",   "yellow", "orange", "purple",   "violet",      "pink",
    "brown",   "black",     "white",  "gray",   "silver", "gold",     "beige",       "cyan",
    "magenta", "turquoise", "teal",   "navy",   "maroon", "crimson",  "olive",       "tan",
    "cream",   "ivory",     "khaki",  "lime",   "indigo", "lavender", "scarlet",     "burgundy",
    "amber",   "coral",     "salmon", "mint",   "aqua",   "charcoal", "transparent", "clear",
    "dark",    "light",     "pale",   "bright"};
constexpr std::string_view kMaterialWords[] = {
    "wood", "metal",     "plastic", "glass",     "ceramic",   "porcelain", "steel",
    "iron", "aluminium", "paper",   "cardboard", "fabric",    "cloth",     "cotton",
    "wool", "leather",   "rubber",  "stone",     "marble",    "concrete",  "silicone",
    "foam", "copper",    "brass",   "bronze",    "chrome",    "bamboo",    "wicker",
    "clay", "cork",      "vinyl",   "nylon",     "polyester", "denim",     "velvet",
    "silk", "linen",     "granite", "tin",       "titanium",  "acrylic",   "carbon"};

struct Rewrite {
  std::string_view from;
  std::string_view to;
};
// Adjectives and spellings that name the same material or colour as a stored noun.
constexpr std::array<Rewrite, 20> kRewrites = {
    {{"wooden", "wood"},       {"woody", "wood"},         {"metallic", "metal"},
     {"metal's", "metal"},     {"glassy", "glass"},       {"woolen", "wool"},
     {"woollen", "wool"},      {"leathery", "leather"},   {"stony", "stone"},
     {"rubbery", "rubber"},    {"steely", "steel"},       {"papery", "paper"},
     {"plasticky", "plastic"}, {"aluminum", "aluminium"}, {"ceramics", "ceramic"},
     {"grey", "gray"},         {"greyish", "gray"},       {"grayish", "gray"},
     {"golden", "gold"},       {"silvery", "silver"}}};

// Nouns used in the plural only (a pair of scissors), and plurals the suffix rules would get
// wrong ("knives" -> "knive").
constexpr std::string_view kPluralOnly[] = {
    "scissors", "pliers", "tongs",    "tweezers",   "glasses",  "sunglasses",
    "goggles",  "shears", "clippers", "binoculars", "trousers", "jeans",
    "pants",    "shorts", "pyjamas",  "pajamas",    "tights"};
constexpr std::array<Rewrite, 10> kIrregularPlurals = {{{"knives", "knife"},
                                                        {"shelves", "shelf"},
                                                        {"leaves", "leaf"},
                                                        {"loaves", "loaf"},
                                                        {"halves", "half"},
                                                        {"scarves", "scarf"},
                                                        {"wolves", "wolf"},
                                                        {"mice", "mouse"},
                                                        {"feet", "foot"},
                                                        {"teeth", "tooth"}}};

template <std::size_t N>
bool contains(const std::string_view (&words)[N], std::string_view word) {
  return std::find(std::begin(words), std::end(words), word) != std::end(words);
}

bool ends_with(std::string_view word, std::string_view suffix) {
  return word.size() >= suffix.size() && word.substr(word.size() - suffix.size()) == suffix;
}

}  // namespace

std::vector<std::string> normalised_words(std::string_view text) {
  std::vector<std::string> words;
  std::string word;
  const auto flush = [&] {
    while (!word.empty() && (word.back() == '-' || word.back() == '\'')) word.pop_back();
    if (!word.empty()) words.push_back(normalise_word(word));
    word.clear();
  };
  for (char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    if (std::isalnum(byte) || byte >= 0x80 || ((c == '-' || c == '\'') && !word.empty())) {
      word += static_cast<char>(std::tolower(byte));
    } else {
      flush();
    }
  }
  flush();
  return words;
}

namespace {

bool has(const std::vector<std::string>& words, std::string_view word) {
  return std::find(words.begin(), words.end(), word) != words.end();
}

//! The head noun naming a modifier of the node's label or name ("kitchen" for "kitchen table").
constexpr double kHeadAsModifier = 0.6;
//! The head noun found only in the description ("hammer" in "handle of a hammer").
constexpr double kHeadInDescription = 0.5;
//! A colour or material word found only in the description ("blue" in "with a blue logo").
constexpr double kAttributeInDescription = 0.6;

using Role = WordRole;

//! A colour or material word against the node's attribute words (empty: unknown).
double attribute_score(const std::vector<std::string>& attribute, std::string_view word,
                       bool in_description) {
  if (has(attribute, word)) return 1.0;
  if (in_description) return kAttributeInDescription;
  return attribute.empty() ? kUnknownAttribute : 0.0;
}

struct PhraseWord {
  std::string original;
  std::string normal;
  Role role;
  bool matched = false;
};

class LexicalPhrase : public PreparedPhrase {
 public:
  explicit LexicalPhrase(const Phrase& phrase) : roled_(assign_roles(phrase)) {
    for (const RoledWord& word : roled_) words_.push_back({word.text, word.normal, word.role});
    for (const PhraseWord& word : words_) {
      if (word.role == Role::kHead) weight_total_ += kHeadWeight;
      if (word.role == Role::kColour) has_colour_ = true;
      if (word.role == Role::kMaterial) has_material_ = true;
      if (word.role == Role::kDetail) ++detail_count_;
    }
    if (has_colour_) weight_total_ += kColourWeight;
    if (has_material_) weight_total_ += kMaterialWeight;
    if (detail_count_ > 0) weight_total_ += kDetailWeight;
  }

  double score(const NodeText& node, double floor) override {
    if (words_.empty()) return 1.0;
    // The head of a label or name is its last word: "table" names a "kitchen table", "kitchen"
    // only qualifies it.
    static const std::vector<std::string> kNone;
    const std::vector<std::string>& label_words = words_of(node.label);
    const std::vector<std::string>& name_words = node.name ? words_of(*node.name) : kNone;
    const auto in_names = [&](const std::string& word) {
      return has(label_words, word) || has(name_words, word);
    };
    const std::vector<std::string>& colours = node.color ? words_of(*node.color) : kNone;
    const std::vector<std::string>& materials = node.material ? words_of(*node.material) : kNone;

    // Cheap components first; the description only when the score can still reach `floor`.
    double label = 0;
    bool head_needs_description = false;
    for (const PhraseWord& word : words_) {
      if (word.role != Role::kHead) continue;
      label = std::max(head_label(word, label_words), head_label(word, name_words));
      head_needs_description = label == 0;
    }
    const double bound =
        (kHeadWeight * (head_needs_description ? kHeadInDescription : label) +
         (has_colour_ ? kColourWeight : 0) + (has_material_ ? kMaterialWeight : 0) +
         (detail_count_ > 0 ? kDetailWeight : 0)) /
        weight_total_;
    if (bound < floor) return bound;

    const std::vector<std::string>& description =
        node.description ? words_of(*node.description) : kNone;
    double colour_sum = 0, material_sum = 0, detail_sum = 0;
    int colour_count = 0, material_count = 0;
    std::vector<bool> matched(words_.size(), false);
    for (std::size_t i = 0; i < words_.size(); ++i) {
      const PhraseWord& word = words_[i];
      const bool in_description = has(description, word.normal);
      switch (word.role) {
        case Role::kHead:
          if (in_names(word.normal) || label > kHeadAsModifier) {
            matched[i] = true;
          } else if (in_description) {
            label = kHeadInDescription;
            matched[i] = true;
          }
          break;
        case Role::kColour:
          ++colour_count;
          colour_sum += attribute_score(colours, word.normal, in_description);
          matched[i] = has(colours, word.normal) || in_description;
          break;
        case Role::kMaterial:
          ++material_count;
          material_sum += attribute_score(materials, word.normal, in_description);
          matched[i] = has(materials, word.normal) || in_description;
          break;
        case Role::kDetail:
          matched[i] = in_description || in_names(word.normal) || has(colours, word.normal) ||
                       has(materials, word.normal);
          detail_sum += matched[i] ? 1.0 : 0.0;
          break;
      }
    }
    for (std::size_t i = 0; i < words_.size(); ++i) words_[i].matched |= matched[i];
    double total = 0;
    for (const PhraseWord& word : words_)
      if (word.role == Role::kHead) total += kHeadWeight * label;
    if (colour_count > 0) total += kColourWeight * colour_sum / colour_count;
    if (material_count > 0) total += kMaterialWeight * material_sum / material_count;
    if (detail_count_ > 0) total += kDetailWeight * detail_sum / detail_count_;
    const bool contradicted = check_details(roled_, description).contradicted > 0;
    return total / weight_total_ * (contradicted ? kContradictedDetail : 1.0);
  }

  bool contradicts(const NodeText& node) override {
    static const std::vector<std::string> kNone;
    const std::vector<std::string>& description =
        node.description ? words_of(*node.description) : kNone;
    const auto against = [&](Role role, const std::optional<std::string_view>& attribute) {
      if (!attribute) return false;
      const std::vector<std::string>& known = words_of(*attribute);
      return std::any_of(words_.begin(), words_.end(), [&](const PhraseWord& word) {
        return word.role == role && !has(known, word.normal) && !has(description, word.normal);
      });
    };
    return against(Role::kColour, node.color) || against(Role::kMaterial, node.material);
  }

  //! The label component of the head against one label or name: its last word 1 ("table" for
  //! "kitchen table"), as spelt (spelling_score), another word of it kHeadAsModifier, else 0.
  static double head_label(const PhraseWord& head, const std::vector<std::string>& words) {
    const double spelt =
        std::max(spelling_score(head.normal, words), spelling_score(head.original, words));
    if ((!words.empty() && words.back() == head.normal) || spelt == 1) return 1;
    if (spelt > 0) return spelt;
    return has(words, head.normal) ? kHeadAsModifier : 0;
  }

  std::vector<UnmatchedWord> unmatched() const override {
    std::vector<UnmatchedWord> words;
    std::set<std::string> seen;
    for (const PhraseWord& word : words_)
      if (!word.matched && seen.insert(word.original).second) words.push_back({word.original, {}});
    return words;
  }

  std::string interpretation() const override {
    std::string out;
    const auto list = [&](Role role, std::string_view title) {
      std::string part;
      for (const PhraseWord& word : words_) {
        if (word.role != role) continue;
        part += part.empty() ? "" : " ";
        part += word.normal;
      }
      if (part.empty()) return;
      out += out.empty() ? "" : "; ";
      out += std::string(title) + ": " + part;
    };
    list(Role::kHead, "label");
    list(Role::kColour, "colour");
    list(Role::kMaterial, "material");
    list(Role::kDetail, "details");
    return out.empty() ? "(any)" : out;
  }

 private:
  //! The normalised words of a label, name, colour, material or description text, tokenised
  //! once per query (many nodes share their texts).
  const std::vector<std::string>& words_of(std::string_view text) {
    auto it = tokenised_.find(text);
    if (it == tokenised_.end())
      it = tokenised_.emplace(std::string(text), normalised_words(text)).first;
    return it->second;
  }

  std::vector<RoledWord> roled_;
  std::vector<PhraseWord> words_;
  std::unordered_map<std::string, std::vector<std::string>, TextHash, std::equal_to<>> tokenised_;
  double weight_total_ = 0;
  bool has_colour_ = false;
  bool has_material_ = false;
  int detail_count_ = 0;
};

}  // namespace

std::vector<RoledWord> assign_roles(const Phrase& phrase) {
  std::vector<RoledWord> words;
  for (std::size_t i = 0; i < phrase.words.size(); ++i) {
    std::string normal = normalise_word(phrase.words[i].text);
    Role role = Role::kDetail;
    if (i < phrase.detail_begin) {
      if (contains(kColourWords, normal)) {
        role = Role::kColour;
      } else if (contains(kMaterialWords, normal)) {
        role = Role::kMaterial;
      }
    }
    words.push_back({phrase.words[i].text, std::move(normal), role, i >= phrase.detail_begin});
  }
  // A material word last names the thing ("the glass", "the drinking glass") unless a class
  // word does ("metal objects"); else the head is the last word before "with" that is no
  // colour or material word.
  const std::size_t name_end = std::min(phrase.detail_begin, words.size());
  if (name_end > 0 && words[name_end - 1].role == Role::kMaterial &&
      phrase.node_class == NodeClass::kUnspecified) {
    words[name_end - 1].role = Role::kHead;
    return words;
  }
  for (std::size_t i = name_end; i-- > 0;) {
    if (words[i].role == Role::kDetail) {
      words[i].role = Role::kHead;
      break;
    }
  }
  return words;
}

double spelling_score(std::string_view head, const std::vector<std::string>& label_words) {
  if (label_words.empty() || head.size() < 4) return 0;
  std::string joined;
  for (const std::string& word : label_words) joined += word;
  if (label_words.size() > 1 && head == joined) return 1;
  const std::string& last = label_words.back();
  if (last.size() < 4 || head == last) return 0;
  // A plural-only form of a singular label ("glasses" and a drinking "glass").
  if (head == last + "es" || head == last + "s") return kMisspeltHead;
  const std::size_t allowed = std::min(head.size(), last.size()) >= 8 ? 2 : 1;
  return edit_distance(head, last) <= allowed ? kMisspeltHead : 0;
}

bool is_colour_word(std::string_view normal) { return contains(kColourWords, normal); }
bool is_material_word(std::string_view normal) { return contains(kMaterialWords, normal); }

bool names_whole_label(const std::vector<RoledWord>& words,
                       const std::vector<std::string>& label_words) {
  if (label_words.size() < 2) return false;
  const auto head = std::find_if(words.begin(), words.end(),
                                 [](const RoledWord& w) { return w.role == WordRole::kHead; });
  if (head == words.end() || head->normal != label_words.back()) return false;
  return std::all_of(label_words.begin(), label_words.end() - 1, [&](const std::string& label) {
    return std::any_of(words.begin(), words.end(),
                       [&](const RoledWord& w) { return !w.after_with && w.normal == label; });
  });
}

DetailCheck check_details(const std::vector<RoledWord>& words,
                          const std::vector<std::string>& description_words) {
  // How far before a noun a description's qualifier may stand ("green screw cap": two words).
  constexpr std::size_t kQualifierReach = 3;
  DetailCheck check;
  for (std::size_t i = 0; i < words.size(); ++i) {
    const std::string& attribute = words[i].normal;
    const bool colour = is_colour_word(attribute);
    if (!words[i].after_with || (!colour && !is_material_word(attribute))) continue;
    const auto same_kind = [&](std::string_view word) {
      return colour ? is_colour_word(word) : is_material_word(word);
    };
    // The noun qualified is the next word ("green cap"); a description may put more words
    // between them ("green screw cap").
    const std::size_t noun = i + 1;
    if (noun >= words.size() || same_kind(words[noun].normal)) continue;
    bool confirmed = false, contradicted = false;
    for (std::size_t at = 0; at < description_words.size(); ++at) {
      if (description_words[at] != words[noun].normal) continue;
      for (std::size_t back = 1; back <= std::min(at, kQualifierReach); ++back) {
        const std::string& before = description_words[at - back];
        if (before == attribute) confirmed = true;
        if (before != attribute && same_kind(before)) contradicted = true;
      }
    }
    if (confirmed) {
      ++check.confirmed;
    } else if (contradicted) {
      ++check.contradicted;
    }
  }
  // A number or code the phrase states ("LAB 3") against a description with others and not it.
  const auto coded = [](std::string_view word) {
    return word.find_first_of("0123456789") != std::string_view::npos;
  };
  const bool description_coded = std::any_of(description_words.begin(), description_words.end(),
                                             [&](const std::string& word) { return coded(word); });
  for (const RoledWord& word : words)
    if (description_coded && coded(word.normal) && !has(description_words, word.normal))
      ++check.contradicted;
  return check;
}

std::string normalise_word(std::string_view word) {
  std::string out(word);
  if (ends_with(out, "'s")) out.resize(out.size() - 2);
  while (!out.empty() && (out.back() == '\'' || out.back() == '-')) out.pop_back();
  for (const Rewrite& rewrite : kRewrites)
    if (out == rewrite.from) return std::string(rewrite.to);
  // Nouns that are plural in form only stay as they are: "scissors" is no "scissor", and
  // "glasses" (spectacles) no "glass". Labels are normalised by the same rule as query words,
  // so a label "scissors" and a query "scissors" meet whatever the rule does.
  if (contains(kPluralOnly, out)) return out;
  for (const Rewrite& rewrite : kIrregularPlurals)
    if (out == rewrite.from) return std::string(rewrite.to);
  // English plurals, conservatively: "mugs", "boxes", "batteries"; not "glass", "cactus".
  const std::string_view view = out;
  if (view.size() > 4 && ends_with(view, "ies")) return out.substr(0, out.size() - 3) + "y";
  if (view.size() > 4 &&
      (ends_with(view, "ches") || ends_with(view, "shes") || ends_with(view, "sses") ||
       ends_with(view, "xes") || ends_with(view, "zes")))
    return out.substr(0, out.size() - 2);
  if (view.size() > 3 && ends_with(view, "s") && !ends_with(view, "ss") && !ends_with(view, "us") &&
      !ends_with(view, "is"))
    return out.substr(0, out.size() - 1);
  return out;
}

const std::vector<std::string>& scorer_names() {
  static const std::vector<std::string> names = {"auto", "semantic", "lexical"};
  return names;
}

std::unique_ptr<PhraseScorer> make_scorer(std::string_view name, std::string* fallback,
                                          const UpdateConfig& config) {
  const auto semantic = [&] {
    return std::make_unique<SemanticScorer>(SimilarityModels::from_config(config.models),
                                            lsf_options(config.lsf));
  };
  if (name == "lexical") return std::make_unique<LexicalScorer>();
  if (name == "semantic") return semantic();
  if (name == "auto") {
    try {
      return semantic();
    } catch (const std::runtime_error& error) {
      if (fallback != nullptr) *fallback = error.what();
      return std::make_unique<LexicalScorer>();
    }
  }
  throw std::invalid_argument("unknown scorer '" + std::string(name) +
                              "' (known: auto, semantic, lexical)");
}

std::unique_ptr<PreparedPhrase> LexicalScorer::prepare(const Phrase& phrase) const {
  return std::make_unique<LexicalPhrase>(phrase);
}

}  // namespace lost3dsg::query
