// query/phrase_scorer.h: how well a node fits the words of a phrase ("the red hammer with a
// scratched head"). The executor prepares each phrase once per query and then scores every
// candidate node through an SQL function, so that a scorer can do its expensive work (embedding
// the phrase) once and cheap work per node.
// Implementations: LexicalScorer (here: deterministic word matching, no models; the golden tests
// and the fallback when no model is installed); a semantic scorer on engine/similarity (word
// vectors, colour names, sentence embeddings) plugs in behind the same interface.
// Thread safety: a PhraseScorer is immutable and may be shared; a PreparedPhrase belongs to one
// query on one thread.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "engine/tracking/update_config.h"
#include "query/ast.h"

namespace lost3dsg::query {

//! Where a scorer gets a node's description embedding, only for the rows that need it.
class DescriptionVectors {
 public:
  virtual ~DescriptionVectors() = default;
  //! The node's (aggregated) description embedding of the scorer's model; empty when none.
  virtual std::span<const float> find(std::int64_t node_id) = 0;
};

//! The text of one node version, as stored (absent attributes are unknown, never "no colour").
struct NodeText {
  std::int64_t id = 0;
  DescriptionVectors* vectors = nullptr;  //!< null when the scorer names no description model
  std::string_view label;
  std::optional<std::string_view> name;
  std::optional<std::string_view> color;
  std::optional<std::string_view> material;
  std::optional<std::string_view> description;
};

//! A phrase word that fitted no scored node, and the nearest word the scorer knows, if any.
struct UnmatchedWord {
  std::string word;
  std::string suggestion;  //!< empty when nothing is near
};

class PreparedPhrase {
 public:
  virtual ~PreparedPhrase() = default;
  //! Score in [0, 1] of `node` for the phrase, 1 a perfect fit. May return any value below
  //! `floor` as soon as it is certain the true score is below `floor` (the caller drops those).
  virtual double score(const NodeText& node, double floor) = 0;
  //! Words of the phrase that fitted no node scored so far (only nodes scored fully count).
  virtual std::vector<UnmatchedWord> unmatched() const = 0;
  //! How the words were read, e.g. "label: hammer; colour: red" (for .explain).
  virtual std::string interpretation() const = 0;
  //! Whether `node` has a known colour or material other than one the phrase states ("the red
  //! mugs" and a blue mug): a list keeps only the nodes that do not.
  virtual bool contradicts(const NodeText& node) = 0;
  //! Called when a scan of this phrase found no node: loosens the reading once, for a rescan,
  //! so that "no node fits" is the answer only when nothing does. False when there is no looser
  //! reading (the semantic scorer has one: a head that fitted no label is read by the sentence
  //! model, "the sprayer" and a spray bottle).
  virtual bool widen() { return false; }
};

class PhraseScorer {
 public:
  virtual ~PhraseScorer() = default;
  //! Short name reported with every answer ("lexical", "semantic").
  virtual std::string name() const = 0;
  //! Prepares the words of `phrase` (its place is not part of it). Never throws for any words.
  virtual std::unique_ptr<PreparedPhrase> prepare(const Phrase& phrase) const = 0;
  //! Nodes scoring below this are not candidates at all.
  virtual double match_threshold() const = 0;
  //! Nodes scoring at least this are counted by "how many" (a confident match).
  virtual double count_threshold() const = 0;
  //! The sentence model whose node description embeddings (table node_embeddings) score()
  //! wants through NodeText::vectors; none: descriptions are read as text.
  virtual std::optional<std::string> description_model() const { return std::nullopt; }
};

//! Weights of the components of a phrase score (renormalised over those the phrase has), and
//! the score of a colour or material asked for against a node where it is unknown: half-way to
//! agreement, never a match (docs/query-language.md, "Scoring").
inline constexpr double kHeadWeight = 0.45;
inline constexpr double kColourWeight = 0.20;
inline constexpr double kMaterialWeight = 0.15;
inline constexpr double kDetailWeight = 0.20;
inline constexpr double kUnknownAttribute = 0.4;

//! What a phrase word says about a node: its colour, its material, what it is (the head: the
//! last other word before "with"), or a detail (every other word, every word after "with").
//! Colour and material words come from small curated lists (docs/query-language.md).
enum class WordRole { kHead, kColour, kMaterial, kDetail };
struct RoledWord {
  std::string text;    //!< as typed
  std::string normal;  //!< normalise_word(text)
  WordRole role;
  bool after_with = false;  //!< a word of the details clause ("with the green cap")
};
//! The words of `phrase` (not its place) with their roles, in order.
std::vector<RoledWord> assign_roles(const Phrase& phrase);

//! Word matching: each word of the phrase is looked up in the node's label and name, colour,
//! material and description, after normalisation (case, plural "mugs", possessive "robot's",
//! material adjectives "wooden" -> "wood", "grey" -> "gray"). The head noun (the last word
//! before "with" that is no colour or material word) weighs most; a colour or material word
//! against a node whose colour/material is unknown counts as half-agreement, never as a match.
//! Components and weights: docs/query-language.md, "Scoring".
class LexicalScorer : public PhraseScorer {
 public:
  std::string name() const override { return "lexical"; }
  std::unique_ptr<PreparedPhrase> prepare(const Phrase& phrase) const override;
  double match_threshold() const override { return 0.5; }
  double count_threshold() const override { return 0.9; }
};

//! Hashes std::string keys and std::string_view look-ups alike, for the per-query memos of the
//! scorers (std::unordered_map<std::string, T, TextHash, std::equal_to<>>): a scan looks up
//! every row's texts, which share long prefixes that make ordered maps compare slowly.
struct TextHash {
  using is_transparent = void;
  std::size_t operator()(std::string_view text) const {
    return std::hash<std::string_view>{}(text);
  }
};

//! Names make_scorer() accepts: "auto" (the default of the commands), "semantic", "lexical".
const std::vector<std::string>& scorer_names();
//! The scorer called `name`. "auto" is the semantic scorer when the offline models load, else
//! the lexical one, with the reason in `fallback` (when not null). Throws std::invalid_argument
//! for an unknown name, std::runtime_error naming the missing file when "semantic" finds no
//! installed model.
//! The semantic scorer compares with the similarity options and models of `config` (a profile,
//! --config): `lsf` (semantics, colour metric) and `models` (the sentence model).
std::unique_ptr<PhraseScorer> make_scorer(std::string_view name, std::string* fallback = nullptr,
                                          const UpdateConfig& config = {});

//! The normal form LexicalScorer compares words in ("Mugs" -> "mug", "wooden" -> "wood"); plural-
//! only nouns stay as they are ("scissors", "glasses").
std::string normalise_word(std::string_view word);
//! The words of a stored text (label, name, description): runs of letters, digits, '-' and '\'',
//! each normalised. Labels go through it as query words go through normalise_word, so that
//! both sides of a comparison are in the same form.
std::vector<std::string> normalised_words(std::string_view text);
//! Whether a normalised word is one of the curated colour (material) words.
bool is_colour_word(std::string_view normal);
bool is_material_word(std::string_view normal);

//! Whether a node's label names the phrase's thing in full: its last word is the phrase's head
//! and every other word of it is a word of the phrase before "with" ("beige tape roll" and the
//! label "tape roll"). Such a label scores as the head's exact match, and its words are no
//! details of the phrase.
bool names_whole_label(const std::vector<RoledWord>& words,
                       const std::vector<std::string>& label_words);

//! The label component of a head spelt like a label: 1 for the label's words run together
//! ("lunchbox" for "lunch box"), kMisspeltHead for a misspelling of the label's last word
//! ("scisors", "flashligth": at most one edit, two from 8 letters, both of 4 letters or more),
//! else 0.
double spelling_score(std::string_view head, const std::vector<std::string>& label_words);
inline constexpr double kMisspeltHead = 0.85;

//! What a description says of the phrase's qualified details: a colour or material word after
//! "with" and the noun it qualifies ("with the green cap"). Confirmed: the description puts the
//! same word before that noun ("green screw cap"); contradicted: it puts another word of the
//! same kind there and not that one ("blue cap"). A number or code of the phrase ("LAB 3") is
//! contradicted by a description that has others ("LAB 7") and not it.
struct DetailCheck {
  int confirmed = 0;
  int contradicted = 0;
};
DetailCheck check_details(const std::vector<RoledWord>& words,
                          const std::vector<std::string>& description_words);
//! A contradicted detail scales the whole score by this: it costs more than the label can gain
//! (0.45 of the weights), so a look-alike with the stated detail ranks first.
inline constexpr double kContradictedDetail = 0.6;

}  // namespace lost3dsg::query
