// engine/similarity/lsf.cpp: encoding attribute texts and evaluating the LSF.
#include "engine/similarity/lsf.h"

#include <Eigen/Core>

#include <algorithm>
#include <stdexcept>

#include "engine/base/text.h"
#include "engine/similarity/word_vectors.h"

namespace lost3dsg {

namespace {

using Component = LsfComponents::Component;

// Scores of WordNet relations; chosen by the measurement in docs/similarity.md.
double relation_score(LexicalRelation relation) {
  switch (relation) {
    case LexicalRelation::same_lemma:
      return 1.0;
    case LexicalRelation::synonym:
      return 0.95;
    case LexicalRelation::hypernym:
      return 0.85;
    case LexicalRelation::minor_synonym:
      return 0.8;
    case LexicalRelation::two_steps:
      return 0.7;
    case LexicalRelation::none:
      break;
  }
  return -1;
}

Eigen::Map<const Eigen::VectorXf> as_eigen(std::span<const float> v) {
  return {v.data(), static_cast<Eigen::Index>(v.size())};
}

// Cosine of two unit vectors of the same model, clamped at 0; nullopt when either is absent.
std::optional<double> unit_cosine(const std::vector<float>& x, const std::vector<float>& y) {
  if (x.empty() || x.size() != y.size()) return std::nullopt;
  return std::max(0.0, static_cast<double>(as_eigen(x).dot(as_eigen(y))));
}

Component similarity(double value) { return {value, AttributeState::present, 0}; }

// No similarity from evidence: dropped out, or 0 when the profile counts it as disagreement.
Component without_evidence(AttributeState state, bool drops_out) {
  if (drops_out) return {std::nullopt, state, 0};
  return {0.0, state, 0};
}

std::vector<float> word_vector(std::string_view text, const Lexicon& lexicon) {
  if (lexicon.word_vectors == nullptr) return {};
  return lexicon.word_vectors->phrase(text).unit;
}

}  // namespace

const char* to_string(AttributeState state) {
  switch (state) {
    case AttributeState::present:
      return "present";
    case AttributeState::missing:
      return "missing";
    case AttributeState::out_of_vocabulary:
      return "out_of_vocabulary";
  }
  return "present";
}

LsfOptions LsfOptions::paper() {
  LsfOptions options;
  options.weights = LsfWeights::paper();
  options.colour_metric = ColourMetric::rgb_euclidean;
  options.lexical_knowledge = false;
  options.missing_drops_out = false;
  options.out_of_vocabulary_drops_out = false;
  options.colour_word_fallback = true;
  options.clamp_description = false;
  return options;
}

std::vector<LsfPart> LsfComponents::dropped() const {
  std::vector<LsfPart> out;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    if (!parts[i].similarity) out.push_back(static_cast<LsfPart>(i));
  }
  return out;
}

bool is_missing_attribute(std::string_view text) {
  const std::string canonical = text::canonical(text);
  if (canonical.empty()) return true;
  const std::string_view first = std::string_view(canonical).substr(0, canonical.find(' '));
  if (first == "unknown" || first == "unclear" || first == "unspecified" || first == "undefined") {
    return true;
  }
  static constexpr std::string_view kMissing[] = {
      "none",     "n a",           "na",          "null",           "nil",
      "nan",      "not specified", "not visible", "not applicable", "not sure",
      "no color", "no colour",     "no material", "no description", "not available"};
  return std::find(std::begin(kMissing), std::end(kMissing), canonical) != std::end(kMissing);
}

TermAttribute encode_term(std::string_view text, const Lexicon& lexicon) {
  TermAttribute term;
  term.text = text::canonical(text);
  term.unit = word_vector(text, lexicon);
  const bool missing = is_missing_attribute(text);
  if (lexicon.wordnet != nullptr && !missing) term.lexical = lexicon.wordnet->term(term.text);
  term.state = missing             ? AttributeState::missing
               : term.unit.empty() ? AttributeState::out_of_vocabulary
                                   : AttributeState::present;
  return term;
}

ColourAttribute encode_colour(std::string_view text, const Lexicon& lexicon) {
  ColourAttribute colour;
  colour.text = text::canonical(text);
  const bool missing = is_missing_attribute(text);
  if (!missing) colour.colours = parse_colour(text).colours;
  colour.unit = word_vector(text, lexicon);
  colour.state = missing ? AttributeState::missing
                 : (colour.colours.empty() && colour.unit.empty())
                     ? AttributeState::out_of_vocabulary
                     : AttributeState::present;
  return colour;
}

LsfAttributes encode_attributes(std::string_view label, std::string_view colour,
                                std::string_view material, std::span<const float> description,
                                const Lexicon& lexicon) {
  return {encode_term(label, lexicon), encode_colour(colour, lexicon),
          encode_term(material, lexicon), description};
}

const TermAttribute& AttributeMemo::term(const std::string& text) {
  auto it = terms_.find(text);
  if (it == terms_.end()) it = terms_.emplace(text, encode_term(text, lexicon_)).first;
  return it->second;
}

const ColourAttribute& AttributeMemo::colour(const std::string& text) {
  auto it = colours_.find(text);
  if (it == colours_.end()) it = colours_.emplace(text, encode_colour(text, lexicon_)).first;
  return it->second;
}

Component compare_terms(const TermAttribute& x, const TermAttribute& y, const LsfOptions& options) {
  const bool missing = x.state == AttributeState::missing || y.state == AttributeState::missing;
  if (missing && options.missing_drops_out) return {std::nullopt, AttributeState::missing, 0};
  if (!x.text.empty() && x.text == y.text) return similarity(1);
  double best = -1;
  if (options.lexical_knowledge) best = relation_score(lexical_relation(x.lexical, y.lexical));
  if (const auto cosine = unit_cosine(x.unit, y.unit)) best = std::max(best, *cosine);
  if (best >= 0) return similarity(best);
  return without_evidence(missing ? AttributeState::missing : AttributeState::out_of_vocabulary,
                          options.out_of_vocabulary_drops_out);
}

Component compare_colours(const ColourAttribute& x, const ColourAttribute& y,
                          const LsfOptions& options) {
  const bool missing = x.state == AttributeState::missing || y.state == AttributeState::missing;
  if (missing && options.missing_drops_out) return {std::nullopt, AttributeState::missing, 0};
  if (!x.text.empty() && x.text == y.text) return similarity(1);
  if (const auto set = colour_set_similarity(x.colours, y.colours, options.colour_metric)) {
    return similarity(*set);
  }
  if (options.colour_word_fallback) {
    if (const auto cosine = unit_cosine(x.unit, y.unit)) return similarity(*cosine);
  }
  return without_evidence(missing ? AttributeState::missing : AttributeState::out_of_vocabulary,
                          options.out_of_vocabulary_drops_out);
}

Component compare_descriptions(std::span<const float> x, std::span<const float> y,
                               const LsfOptions& options) {
  if (!x.empty() && !y.empty() && x.size() != y.size()) {
    throw std::invalid_argument("description embeddings of different dimensions (" +
                                std::to_string(x.size()) + " and " + std::to_string(y.size()) +
                                "): vectors of different models are never compared");
  }
  const double squared = x.empty() || y.empty()
                             ? 0.0
                             : static_cast<double>(as_eigen(x).squaredNorm()) *
                                   static_cast<double>(as_eigen(y).squaredNorm());
  if (!(squared > 0)) return without_evidence(AttributeState::missing, options.missing_drops_out);
  double cosine = static_cast<double>(as_eigen(x).dot(as_eigen(y))) / std::sqrt(squared);
  cosine = std::clamp(cosine, options.clamp_description ? 0.0 : -1.0, 1.0);
  return similarity(cosine);
}

LsfComponents lsf(const LsfAttributes& x, const LsfAttributes& y, const LsfOptions& options) {
  LsfComponents out;
  auto& parts = out.parts;
  parts[static_cast<std::size_t>(LsfPart::label)] = compare_terms(x.label, y.label, options);
  parts[static_cast<std::size_t>(LsfPart::colour)] = compare_colours(x.colour, y.colour, options);
  parts[static_cast<std::size_t>(LsfPart::material)] =
      compare_terms(x.material, y.material, options);
  parts[static_cast<std::size_t>(LsfPart::description)] =
      compare_descriptions(x.description, y.description, options);
  const std::array<double, 4> weights = {options.weights.label, options.weights.colour,
                                         options.weights.material, options.weights.description};
  double used = 0;
  double sum = 0;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    if (!parts[i].similarity || !(weights[i] > 0)) continue;
    used += weights[i];
    sum += weights[i] * *parts[i].similarity;
  }
  if (!(used > 0)) return out;  // no evidence: every weighted component dropped out
  for (std::size_t i = 0; i < parts.size(); ++i) {
    if (parts[i].similarity && weights[i] > 0) parts[i].weight = weights[i] / used;
  }
  out.total = sum / used;
  return out;
}

}  // namespace lost3dsg
