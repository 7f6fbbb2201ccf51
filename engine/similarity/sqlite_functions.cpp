// engine/similarity/sqlite_functions.cpp: SQL wrappers around lsf.h, compiled twice (engine and
// loadable extension; see the header).
#ifdef LOST3DSG_SQLITE_EXTENSION
#include <sqlite3ext.h>
SQLITE_EXTENSION_INIT3
#else
#include <sqlite3.h>
#endif

#include "engine/similarity/sqlite_functions.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstring>
#include <memory>
#include <new>
#include <stdexcept>
#include <string>
#include <unordered_map>

#include "engine/similarity/word_vectors.h"
#include "engine/similarity/wordnet.h"

namespace lost3dsg {
#ifdef LOST3DSG_SQLITE_EXTENSION
inline namespace sqlite_extension {
#else
inline namespace sqlite_core {
#endif

namespace {

constexpr std::size_t kMaxCachedTexts = 4096;

// One registration's context, its lazily found resources and its cache of encoded texts.
class FunctionState {
 public:
  explicit FunctionState(const SimilarityContext& context) : context_(context) {}

  const LsfOptions& options() const { return context_.options; }

  //! Called at the start of every function call, so that references handed out during one call
  //! stay valid (unordered_map references survive insertions, not clear()).
  void begin_call() {
    if (terms_.size() + colours_.size() > kMaxCachedTexts) {
      terms_.clear();
      colours_.clear();
    }
  }

  const TermAttribute& term(std::string_view text) {
    const std::string key(text);
    if (auto it = terms_.find(key); it != terms_.end()) return it->second;
    // A missing attribute that drops out needs no vectors (and no model file).
    const bool needs_vectors = !(is_missing_attribute(text) && options().missing_drops_out);
    TermAttribute term = encode_term(text, needs_vectors ? lexicon() : Lexicon{});
    if (!needs_vectors) term.state = AttributeState::missing;
    return terms_.emplace(key, std::move(term)).first->second;
  }

  const ColourAttribute& colour(std::string_view text) {
    const std::string key(text);
    if (auto it = colours_.find(key); it != colours_.end()) return it->second;
    // Table colours need no word vectors; only the fallback does.
    ColourAttribute colour = encode_colour(text, Lexicon{});
    const bool compared_as_text = colour.state == AttributeState::missing
                                      ? !options().missing_drops_out
                                      : colour.colours.empty();
    if (compared_as_text && options().colour_word_fallback) colour = encode_colour(text, lexicon());
    return colours_.emplace(key, std::move(colour)).first->second;
  }

 private:
  Lexicon lexicon() {
    Lexicon out;
    out.word_vectors =
        context_.word_vectors != nullptr ? context_.word_vectors : &WordVectors::shared_default();
    if (options().lexical_knowledge) {
      out.wordnet = context_.wordnet != nullptr ? context_.wordnet : WordNet::shared_default();
    }
    return out;
  }

  SimilarityContext context_;
  std::unordered_map<std::string, TermAttribute> terms_;
  std::unordered_map<std::string, ColourAttribute> colours_;
};

FunctionState& state_of(sqlite3_context* context) {
  return **static_cast<std::shared_ptr<FunctionState>*>(sqlite3_user_data(context));
}

// SQL NULL is the empty text: a missing attribute.
std::string_view text_argument(sqlite3_value* value) {
  if (sqlite3_value_type(value) == SQLITE_NULL) return {};
  const unsigned char* text = sqlite3_value_text(value);
  const int size = sqlite3_value_bytes(value);
  if (text == nullptr) return {};
  return {reinterpret_cast<const char*>(text), static_cast<std::size_t>(size)};
}

// A float32 BLOB copied out (SQLite's buffer need not be aligned); NULL or empty: no vector.
std::vector<float> vector_argument(sqlite3_value* value, const char* function, int index) {
  const int type = sqlite3_value_type(value);
  if (type == SQLITE_NULL) return {};
  if (type != SQLITE_BLOB) {
    throw std::invalid_argument(std::string(function) + "(): argument " +
                                std::to_string(index + 1) +
                                " must be a BLOB of little-endian float32");
  }
  const void* data = sqlite3_value_blob(value);
  const auto size = static_cast<std::size_t>(sqlite3_value_bytes(value));
  if (size % sizeof(float) != 0) {
    throw std::invalid_argument(std::string(function) + "(): argument " +
                                std::to_string(index + 1) + " has " + std::to_string(size) +
                                " bytes, not a multiple of 4 (float32)");
  }
  std::vector<float> out(size / sizeof(float));
  if (size > 0) std::memcpy(out.data(), data, size);
  return out;
}

void result(sqlite3_context* context, const std::optional<double>& value) {
  if (value) {
    sqlite3_result_double(context, *value);
  } else {
    sqlite3_result_null(context);
  }
}

// Runs `body`, turning exceptions into SQL errors: nothing may unwind through SQLite's C frames.
template <typename Body>
void guarded(sqlite3_context* context, Body&& body) {
  try {
    state_of(context).begin_call();
    body(state_of(context));
  } catch (const std::bad_alloc&) {
    sqlite3_result_error_nomem(context);
  } catch (const std::exception& e) {
    sqlite3_result_error(context, e.what(), -1);
  }
}

void cosine_function(sqlite3_context* context, int, sqlite3_value** argv) {
  guarded(context, [&](FunctionState&) {
    const std::vector<float> a = vector_argument(argv[0], "cosine", 0);
    const std::vector<float> b = vector_argument(argv[1], "cosine", 1);
    if (a.empty() || b.empty()) return sqlite3_result_null(context);
    if (a.size() != b.size()) {
      throw std::invalid_argument("cosine(): vectors of " + std::to_string(a.size()) + " and " +
                                  std::to_string(b.size()) + " dimensions");
    }
    double dot = 0, aa = 0, bb = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
      dot += static_cast<double>(a[i]) * b[i];
      aa += static_cast<double>(a[i]) * a[i];
      bb += static_cast<double>(b[i]) * b[i];
    }
    if (!(aa > 0 && bb > 0) || !std::isfinite(dot)) return sqlite3_result_null(context);
    sqlite3_result_double(context, dot / std::sqrt(aa * bb));
  });
}

void colour_function(sqlite3_context* context, int, sqlite3_value** argv) {
  guarded(context, [&](FunctionState& state) {
    const ColourAttribute& a = state.colour(text_argument(argv[0]));
    const ColourAttribute& b = state.colour(text_argument(argv[1]));
    result(context, compare_colours(a, b, state.options()).similarity);
  });
}

void term_function(sqlite3_context* context, int, sqlite3_value** argv) {
  guarded(context, [&](FunctionState& state) {
    const TermAttribute& a = state.term(text_argument(argv[0]));
    const TermAttribute& b = state.term(text_argument(argv[1]));
    result(context, compare_terms(a, b, state.options()).similarity);
  });
}

LsfComponents evaluate(FunctionState& state, sqlite3_value** argv, const char* function) {
  const std::vector<float> description_a = vector_argument(argv[3], function, 3);
  const std::vector<float> description_b = vector_argument(argv[7], function, 7);
  const LsfAttributes a{state.term(text_argument(argv[0])), state.colour(text_argument(argv[1])),
                        state.term(text_argument(argv[2])), description_a};
  const LsfAttributes b{state.term(text_argument(argv[4])), state.colour(text_argument(argv[5])),
                        state.term(text_argument(argv[6])), description_b};
  return lsf(a, b, state.options());
}

void lsf_function(sqlite3_context* context, int, sqlite3_value** argv) {
  guarded(context,
          [&](FunctionState& state) { result(context, evaluate(state, argv, "lsf").total); });
}

void lsf_components_function(sqlite3_context* context, int, sqlite3_value** argv) {
  guarded(context, [&](FunctionState& state) {
    const LsfComponents components = evaluate(state, argv, "lsf_components");
    const LsfWeights& weights = state.options().weights;
    nlohmann::json out;
    out["total"] = components.total ? nlohmann::json(*components.total) : nlohmann::json(nullptr);
    out["dropped"] = nlohmann::json::array();
    for (std::size_t i = 0; i < components.parts.size(); ++i) {
      const LsfComponents::Component& part = components.parts[i];
      const std::string name(kLsfPartNames[i]);
      out[name] = {{"similarity",
                    part.similarity ? nlohmann::json(*part.similarity) : nlohmann::json(nullptr)},
                   {"weight", part.weight},
                   {"state", to_string(part.state)}};
      if (!part.similarity) out["dropped"].push_back(name);
    }
    out["weights"] = {{"label", weights.label},
                      {"colour", weights.colour},
                      {"material", weights.material},
                      {"description", weights.description}};
    const std::string json = out.dump();
    sqlite3_result_text(context, json.c_str(), static_cast<int>(json.size()), SQLITE_TRANSIENT);
  });
}

}  // namespace

void register_similarity_functions(sqlite3* db, const SimilarityContext& context) {
  struct Function {
    const char* name;
    int arguments;
    void (*body)(sqlite3_context*, int, sqlite3_value**);
  };
  static constexpr Function kFunctions[] = {
      {"cosine", 2, cosine_function},
      {"colour_similarity", 2, colour_function},
      {"label_similarity", 2, term_function},
      {"material_similarity", 2, term_function},
      {"lsf", 8, lsf_function},
      {"lsf_components", 8, lsf_components_function},
  };
  const auto state = std::make_shared<FunctionState>(context);
  for (const Function& f : kFunctions) {
    // Each function owns a reference to the state; SQLite destroys it with the function (or at
    // once if registration fails).
    auto* owner = new std::shared_ptr<FunctionState>(state);
    const int rc = sqlite3_create_function_v2(
        db, f.name, f.arguments, SQLITE_UTF8 | SQLITE_DETERMINISTIC | SQLITE_INNOCUOUS, owner,
        f.body, nullptr, nullptr,
        [](void* p) { delete static_cast<std::shared_ptr<FunctionState>*>(p); });
    if (rc != SQLITE_OK) {
      throw std::runtime_error(std::string("cannot register SQL function ") + f.name + ": " +
                               sqlite3_errmsg(db));
    }
  }
}

}  // namespace sqlite_core / sqlite_extension
}  // namespace lost3dsg
