// engine/similarity/wordnet.h: exact noun knowledge from WordNet 3.0 (synonyms, hypernyms) and
// morphology (cups -> cup, wooden -> wood, metallic -> metal), for labels and materials.
// Reads the Debian wordnet-base files (index.noun, data.noun, index.adj, noun.exc) in place from
// read-only memory mappings: opening costs a few milliseconds and no parsing.
// Only senses of physical things count (lexicographer files noun.animal, noun.artifact, noun.food,
// noun.object, noun.person, noun.plant, noun.substance): "mug" as a face never meets "pan" as a
// face. Errors: open() returns nullopt when the files are absent; a malformed line is skipped,
// never a crash. Thread safety: immutable after open(); any number of threads may look up at once.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace lost3dsg {

//! What WordNet knows about one label or material, precomputed so that comparing two is a few
//! merges of short sorted lists.
struct LexicalTerm {
  std::string lemma;                   //!< base noun ("wood" for "wooden"); empty if not a noun
  std::vector<std::uint32_t> synsets;  //!< physical noun senses (data.noun offsets), sorted
  //! Those of `synsets` seen in WordNet's sense-tagged corpus, or all of them when the word was
  //! never tagged: only these make full synonyms, the other shared senses minor ones. "phone" is an
  //! earphone only in an untagged third sense, so phones and headphones are no synonyms; hammer and
  //! mallet share only the percussionist's mallet, so a mallet is a hammer (hypernym), not the same
  //! thing.
  std::vector<std::uint32_t> principal;
  std::vector<std::uint32_t> parents;       //!< their direct hypernyms, sorted
  std::vector<std::uint32_t> grandparents;  //!< hypernyms of `parents`, sorted
  bool known() const { return !lemma.empty(); }
};

//! How two terms relate, closest first.
enum class LexicalRelation {
  same_lemma,  //!< the same noun after morphology (wooden / wood, cups / cup)
  synonym,     //!< a shared principal sense (sofa / couch)
  hypernym,    //!< one is a direct hypernym of the other (sneaker / shoe)
  //! A shared sense that is principal for one word only: torch / flashlight (the British torch
  //! is untagged), phone / headphones (the earphone is phone's third sense).
  minor_synonym,
  two_steps,  //!< siblings or grandparent (cup / bowl, pen / pencil)
  none,
};

//! The closest relation between two terms; none when either is unknown.
LexicalRelation lexical_relation(const LexicalTerm& x, const LexicalTerm& y);

class WordNet {
 public:
  //! $LOST3DSG_WORDNET if set, else /usr/share/wordnet (Debian wordnet-base).
  static std::filesystem::path default_dir();
  //! Opens the WordNet files in `dir`; nullopt when any of them is missing or unreadable.
  static std::optional<WordNet> open(const std::filesystem::path& dir = default_dir());
  //! The process's one copy of open(), opened on first call (thread-safe); null when absent.
  static const WordNet* shared_default();

  WordNet(WordNet&&) noexcept;
  WordNet& operator=(WordNet&&) noexcept;
  ~WordNet();

  //! The knowledge about `text` (any case; words joined by '_' as WordNet lemmas are). Unknown
  //! words give a term with known() false.
  LexicalTerm term(std::string_view text) const;

  struct Impl;  //!< the mapped files; defined in wordnet.cpp only
  explicit WordNet(std::unique_ptr<Impl> impl);

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace lost3dsg
