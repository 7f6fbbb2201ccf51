// engine/similarity/wordnet.cpp: binary search in the sorted WordNet index files, synsets read at
// their byte offsets in data.noun, and WordNet's own detachment rules plus material suffixes.
#include "engine/similarity/wordnet.h"

#include <algorithm>
#include <charconv>
#include <cstdlib>
#include <fstream>
#include <unordered_map>

#include "engine/base/mapped_file.h"
#include "engine/base/text.h"

namespace lost3dsg {

namespace {

// Lexicographer files of physical things (WordNet lexnames numbers).
bool is_physical(int lex_file) {
  switch (lex_file) {
    case 5:   // noun.animal
    case 6:   // noun.artifact
    case 13:  // noun.food
    case 17:  // noun.object
    case 18:  // noun.person
    case 20:  // noun.plant
    case 27:  // noun.substance
      return true;
    default:
      return false;
  }
}

std::vector<std::string_view> fields_of(std::string_view line) {
  std::vector<std::string_view> out;
  for (std::size_t i = 0; i < line.size();) {
    while (i < line.size() && line[i] == ' ') ++i;
    std::size_t j = i;
    while (j < line.size() && line[j] != ' ') ++j;
    if (j > i) out.push_back(line.substr(i, j - i));
    i = j;
  }
  return out;
}

template <typename T>
std::optional<T> number(std::string_view field, int base = 10) {
  T value{};
  auto [end, error] = std::from_chars(field.data(), field.data() + field.size(), value, base);
  if (error != std::errc() || end != field.data() + field.size()) return std::nullopt;
  return value;
}

// The line whose first field is `key` in a file of lines sorted by byte order (WordNet index
// files; their licence header lines start with spaces and sort first).
std::string_view find_line(std::string_view file, std::string_view key) {
  std::size_t lo = 0, hi = file.size();
  while (lo < hi) {
    const std::size_t mid = lo + (hi - lo) / 2;
    const std::size_t previous = file.rfind('\n', mid == 0 ? 0 : mid - 1);
    std::size_t start = (previous == std::string_view::npos || mid == 0) ? 0 : previous + 1;
    if (start < lo) start = lo;
    std::size_t end = file.find('\n', start);
    if (end == std::string_view::npos) end = file.size();
    const std::string_view line = file.substr(start, end - start);
    const std::string_view line_key = line.substr(0, line.find(' '));
    if (line_key == key) return line;
    if (line_key < key) {
      lo = end + 1;
    } else {
      hi = start;
    }
  }
  return {};
}

void sort_unique(std::vector<std::uint32_t>& v) {
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
}

bool intersects(const std::vector<std::uint32_t>& x, const std::vector<std::uint32_t>& y) {
  auto i = x.begin();
  auto j = y.begin();
  while (i != x.end() && j != y.end()) {
    if (*i == *j) return true;
    if (*i < *j) {
      ++i;
    } else {
      ++j;
    }
  }
  return false;
}

}  // namespace

struct WordNet::Impl {
  MappedFile index_noun;
  MappedFile data_noun;
  MappedFile index_adj;
  std::unordered_map<std::string, std::string> noun_exceptions;  //!< irregular plurals

  bool is_noun(std::string_view lemma) const {
    return !find_line(index_noun.bytes(), lemma).empty();
  }
  bool is_adjective(std::string_view lemma) const {
    return !find_line(index_adj.bytes(), lemma).empty();
  }

  struct Senses {
    std::vector<std::uint32_t> offsets;  //!< most frequent first
    std::size_t tagged = 0;  //!< the first `tagged` were seen in WordNet's sense-tagged corpus
  };

  // index.noun: lemma pos synset_cnt p_cnt [ptr_symbol...] sense_cnt tagsense_cnt offsets...
  Senses senses(std::string_view lemma) const {
    const std::vector<std::string_view> f = fields_of(find_line(index_noun.bytes(), lemma));
    if (f.size() < 4) return {};
    const auto synset_count = number<std::size_t>(f[2]);
    const auto pointer_count = number<std::size_t>(f[3]);
    if (!synset_count || !pointer_count || f.size() < 6 + *pointer_count + *synset_count) return {};
    Senses out;
    out.tagged = number<std::size_t>(f[5 + *pointer_count]).value_or(0);
    for (std::size_t i = 0; i < *synset_count; ++i) {
      if (auto offset = number<std::uint32_t>(f[6 + *pointer_count + i]))
        out.offsets.push_back(*offset);
    }
    return out;
  }

  struct Synset {
    int lex_file = -1;
    std::vector<std::uint32_t> hypernyms;
  };

  // data.noun at byte `offset`: offset lex_filenum ss_type w_cnt [word lex_id]... p_cnt
  // [pointer_symbol offset pos source/target]... | gloss
  std::optional<Synset> synset(std::uint32_t offset) const {
    const std::string_view data = data_noun.bytes();
    if (offset >= data.size()) return std::nullopt;
    std::string_view line = data.substr(offset, data.find('\n', offset) - offset);
    line = line.substr(0, line.find(" | "));
    const std::vector<std::string_view> f = fields_of(line);
    if (f.size() < 4 || number<std::uint32_t>(f[0]) != offset) return std::nullopt;
    Synset out;
    out.lex_file = number<int>(f[1]).value_or(-1);
    const auto word_count = number<std::size_t>(f[3], 16);
    if (!word_count) return std::nullopt;
    const std::size_t at = 4 + 2 * *word_count;
    const auto pointer_count = at < f.size() ? number<std::size_t>(f[at]) : std::nullopt;
    if (!pointer_count || f.size() < at + 1 + 4 * *pointer_count) return std::nullopt;
    for (std::size_t i = 0; i < *pointer_count; ++i) {
      const std::string_view symbol = f[at + 1 + 4 * i];
      if (symbol != "@" && symbol != "@i") continue;
      if (auto target = number<std::uint32_t>(f[at + 2 + 4 * i])) out.hypernyms.push_back(*target);
    }
    return out;
  }

  // The base noun of `lemma`: itself, an irregular or regular singular (WordNet's detachment
  // rules), or the noun of a material adjective (wooden, metallic, glassy, woollen, stony).
  std::string base_noun(const std::string& lemma) const {
    const bool noun = is_noun(lemma);
    const bool adjective = is_adjective(lemma);
    std::vector<std::string> candidates;
    if (!noun) {
      if (auto it = noun_exceptions.find(lemma); it != noun_exceptions.end()) {
        candidates.push_back(it->second);
      }
      static const std::pair<std::string_view, std::string_view> kPlurals[] = {
          {"s", ""},      {"ses", "s"},   {"xes", "x"},   {"zes", "z"},
          {"ches", "ch"}, {"shes", "sh"}, {"men", "man"}, {"ies", "y"}};
      for (auto [suffix, replacement] : kPlurals) {
        if (lemma.size() > suffix.size() + 1 && lemma.ends_with(suffix)) {
          candidates.push_back(lemma.substr(0, lemma.size() - suffix.size()) +
                               std::string(replacement));
        }
      }
    }
    if (adjective || !noun) {
      static const std::pair<std::string_view, std::string_view> kMaterials[] = {
          {"en", ""}, {"lic", ""}, {"ic", ""}, {"y", ""}, {"y", "e"}};
      for (auto [suffix, replacement] : kMaterials) {
        if (lemma.size() <= suffix.size() + 2 || !lemma.ends_with(suffix)) continue;
        std::string stem = lemma.substr(0, lemma.size() - suffix.size());
        candidates.push_back(stem + std::string(replacement));
        if (replacement.empty() && stem[stem.size() - 1] == stem[stem.size() - 2]) {
          candidates.push_back(stem.substr(0, stem.size() - 1));  // woollen, furry
        }
      }
    }
    for (const std::string& candidate : candidates) {
      if (candidate != lemma && is_noun(candidate)) return candidate;
    }
    return noun ? lemma : std::string();
  }
};

LexicalRelation lexical_relation(const LexicalTerm& x, const LexicalTerm& y) {
  if (!x.known() || !y.known()) return LexicalRelation::none;
  if (x.lemma == y.lemma) return LexicalRelation::same_lemma;
  if (intersects(x.principal, y.principal)) return LexicalRelation::synonym;
  if (intersects(x.synsets, y.parents) || intersects(y.synsets, x.parents)) {
    return LexicalRelation::hypernym;
  }
  if (intersects(x.synsets, y.synsets)) return LexicalRelation::minor_synonym;
  if (intersects(x.parents, y.parents) || intersects(x.synsets, y.grandparents) ||
      intersects(y.synsets, x.grandparents)) {
    return LexicalRelation::two_steps;
  }
  return LexicalRelation::none;
}

std::filesystem::path WordNet::default_dir() {
  const char* env = std::getenv("LOST3DSG_WORDNET");
  if (env != nullptr && *env != '\0') return env;
  return "/usr/share/wordnet";
}

std::optional<WordNet> WordNet::open(const std::filesystem::path& dir) {
  std::error_code error;
  for (const char* name : {"index.noun", "data.noun", "index.adj"}) {
    if (!std::filesystem::is_regular_file(dir / name, error)) return std::nullopt;
  }
  try {
    auto impl = std::make_unique<Impl>(
        Impl{MappedFile::open(dir / "index.noun", MappedFile::Use::random_access),
             MappedFile::open(dir / "data.noun", MappedFile::Use::random_access),
             MappedFile::open(dir / "index.adj", MappedFile::Use::random_access),
             {}});
    std::ifstream exceptions(dir / "noun.exc");
    std::string inflected, base;
    while (exceptions >> inflected >> base) {
      impl->noun_exceptions.emplace(inflected, base);
      exceptions.ignore(1 << 16, '\n');
    }
    return WordNet(std::move(impl));
  } catch (const std::runtime_error&) {
    return std::nullopt;  // unreadable: the caller works without WordNet
  }
}

const WordNet* WordNet::shared_default() {
  static const std::optional<WordNet> wordnet = open();
  return wordnet ? &*wordnet : nullptr;
}

WordNet::WordNet(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
WordNet::WordNet(WordNet&&) noexcept = default;
WordNet& WordNet::operator=(WordNet&&) noexcept = default;
WordNet::~WordNet() = default;

LexicalTerm WordNet::term(std::string_view text) const {
  LexicalTerm out;
  std::string lemma;
  const std::string lower = text::ascii_lower(text);
  for (std::string_view word : text::words(lower)) {
    if (!lemma.empty()) lemma += '_';
    lemma += word;
  }
  if (lemma.empty()) return out;
  out.lemma = impl_->base_noun(lemma);
  if (out.lemma.empty()) return out;
  const Impl::Senses senses = impl_->senses(out.lemma);
  for (std::size_t rank = 0; rank < senses.offsets.size(); ++rank) {
    const std::uint32_t offset = senses.offsets[rank];
    const auto synset = impl_->synset(offset);
    if (!synset || !is_physical(synset->lex_file)) continue;
    out.synsets.push_back(offset);
    if (rank < senses.tagged || senses.tagged == 0) out.principal.push_back(offset);
    for (std::uint32_t parent : synset->hypernyms) {
      out.parents.push_back(parent);
      if (const auto up = impl_->synset(parent)) {
        out.grandparents.insert(out.grandparents.end(), up->hypernyms.begin(), up->hypernyms.end());
      }
    }
  }
  sort_unique(out.synsets);
  sort_unique(out.principal);
  sort_unique(out.parents);
  sort_unique(out.grandparents);
  return out;
}

}  // namespace lost3dsg
