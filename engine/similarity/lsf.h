// engine/similarity/lsf.h: the Lost Similarity Function between a detection and a stored object.
//   LSF = a s_label + b s_colour + c s_material + d s_description        (docs/similarity.md)
// A component whose attribute is missing on either side ("unknown", empty, absent) or, by option,
// out of vocabulary drops out, and the weights of the others are renormalised: a missing attribute
// never counts as agreement. When every component drops out the result is "no evidence" (no
// total), neither 0 nor 1.
// Components:
//   label, material  identical canonical text 1; else the cosine of (mean) word vectors clamped at
//                    0; with lexical knowledge (our default) the maximum of that and the WordNet
//                    relation's score (same noun after morphology 1, synonym 0.95, direct hypernym
//                    0.85, two steps 0.7; measured in docs/similarity.md).
//   colour           colour_set_similarity() of the parsed colour sets (colour.h); a colour text
//                    that names no colour falls back to the word vectors of the texts, as above.
//   description      cosine of the two sentence embeddings (caller-supplied, same model).
// Evaluation works on LsfAttributes prepared once per text (encode_attributes()): 0.16 us with
// 384-d descriptions (bench/similarity_bench.cpp).
// Errors: lsf() throws std::invalid_argument when two description embeddings differ in dimension
// (vectors of different models); nothing else throws, for any input. Thread safety: everything
// here is pure; LsfAttributes are plain values (the description span is the caller's).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "engine/similarity/colour.h"
#include "engine/similarity/wordnet.h"

namespace lost3dsg {

class WordVectors;

//! Weights of the four components; they need not sum to 1 (the total divides by the weights used).
struct LsfWeights {
  double label = 0.15;
  double colour = 0.30;
  double material = 0.15;
  double description = 0.40;
  //! The paper: 0.15 / 0.30 / 0.15 / 0.40.
  static LsfWeights paper() { return {}; }
  //! The last version of the authors' public code: 0.05 / 0.30 / 0.15 / 0.50.
  static LsfWeights paper_code() { return {0.05, 0.30, 0.15, 0.50}; }
};

struct LsfOptions {
  LsfWeights weights;
  ColourMetric colour_metric = ColourMetric::rgb_euclidean;
  //! WordNet relations and morphology raise label and material similarity (not in the paper).
  bool lexical_knowledge = true;
  //! Missing attributes drop out. false (paper): they are compared as text, so "unknown" meets
  //! "unknown" as identical strings (1), and an absent description scores 0.
  bool missing_drops_out = true;
  //! Out-of-vocabulary words drop out. false (paper): they score 0.
  bool out_of_vocabulary_drops_out = true;
  //! Colour texts that name no colour are compared by word vectors (the paper does this too).
  bool colour_word_fallback = true;
  //! Negative description cosines count as 0 (false in the paper: raw cosine).
  bool clamp_description = true;

  //! Our default.
  static LsfOptions ours() { return {}; }
  //! The method as published (docs/scene-update.md, "The paper").
  static LsfOptions paper();
};

//! Why a component has no similarity.
enum class AttributeState : std::uint8_t {
  present,
  missing,            //!< "unknown", empty, "n/a", ... (is_missing_attribute)
  out_of_vocabulary,  //!< no word vector (and no colour name)
};

//! The state's name in JSON and tables: "present", "missing" or "out_of_vocabulary".
const char* to_string(AttributeState state);

//! A label or material, prepared once for many comparisons.
struct TermAttribute {
  std::string text;                                //!< canonical (text::canonical)
  AttributeState state = AttributeState::missing;  //!< out_of_vocabulary: no word vector
  std::vector<float> unit;  //!< unit word vector (mean of words); empty when out of vocabulary
  LexicalTerm lexical;      //!< WordNet knowledge; empty without WordNet
};

//! A colour text, prepared once.
struct ColourAttribute {
  std::string text;  //!< canonical
  AttributeState state = AttributeState::missing;
  std::vector<Colour> colours;  //!< parsed; empty when the text names no colour
  std::vector<float> unit;      //!< word vector of the text, for the fallback
};

//! One side of an LSF evaluation: a detection's or a node's attributes, as vectors.
struct LsfAttributes {
  TermAttribute label;
  ColourAttribute colour;
  TermAttribute material;
  std::span<const float> description;  //!< sentence embedding, owned by the caller; empty: missing
};

enum class LsfPart : std::uint8_t { label, colour, material, description };
inline constexpr std::array<std::string_view, 4> kLsfPartNames = {"label", "colour", "material",
                                                                  "description"};

//! The LSF with every component, for audit (observations) and ablation.
struct LsfComponents {
  struct Component {
    std::optional<double> similarity;  //!< in [0, 1] (description: [-1, 1] if not clamped);
                                       //!< nullopt: dropped out
    AttributeState state = AttributeState::present;  //!< why it dropped out
    double weight = 0;  //!< weight in the total after renormalisation; 0 when dropped out
  };
  std::array<Component, 4> parts;  //!< indexed by LsfPart
  std::optional<double> total;     //!< nullopt: no evidence (every component dropped out)

  const Component& operator[](LsfPart part) const { return parts[static_cast<std::size_t>(part)]; }
  //! The components that dropped out.
  std::vector<LsfPart> dropped() const;
};

//! Where label, material and colour texts get their vectors and knowledge; either may be null
//! (no word vectors: every word is out of vocabulary; no WordNet: no lexical knowledge).
struct Lexicon {
  const WordVectors* word_vectors = nullptr;
  const WordNet* wordnet = nullptr;
};

//! True for texts that mean "no attribute": empty, "unknown...", "none", "n/a", "null", "unclear",
//! "unspecified", "not visible", "?" (after canonicalisation).
bool is_missing_attribute(std::string_view text);

TermAttribute encode_term(std::string_view text, const Lexicon& lexicon);
ColourAttribute encode_colour(std::string_view text, const Lexicon& lexicon);
//! All four; `description` must outlive the result.
LsfAttributes encode_attributes(std::string_view label, std::string_view colour,
                                std::string_view material, std::span<const float> description,
                                const Lexicon& lexicon);

//! encode_term and encode_colour, remembered by text: a scene repeats few labels, colours and
//! materials, and encoding one (WordNet senses, word vectors) costs far more than finding it.
//! A returned reference stays valid as long as the memo. Not thread-safe.
class AttributeMemo {
 public:
  explicit AttributeMemo(const Lexicon& lexicon) : lexicon_(lexicon) {}
  const TermAttribute& term(const std::string& text);
  const ColourAttribute& colour(const std::string& text);

 private:
  Lexicon lexicon_;
  std::unordered_map<std::string, TermAttribute> terms_;
  std::unordered_map<std::string, ColourAttribute> colours_;
};

//! Each component on its own (the SQL functions label_similarity etc.); weight is left 0.
LsfComponents::Component compare_terms(const TermAttribute& x, const TermAttribute& y,
                                       const LsfOptions& options);
LsfComponents::Component compare_colours(const ColourAttribute& x, const ColourAttribute& y,
                                         const LsfOptions& options);
LsfComponents::Component compare_descriptions(std::span<const float> x, std::span<const float> y,
                                              const LsfOptions& options);

//! The LSF of two attribute sets.
LsfComponents lsf(const LsfAttributes& x, const LsfAttributes& y, const LsfOptions& options);

}  // namespace lost3dsg
