// engine/embedding/wordpiece.h: BERT uncased tokenisation (basic split + greedy WordPiece).
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace lost3dsg {

//! The tokenizer of BERT uncased models (HuggingFace BertNormalizer + BertPreTokenizer +
//! WordPiece):
//!  1. UTF-8 decoding; each byte that is not part of a valid UTF-8 sequence (also overlong forms,
//!     surrogates, code points above U+10FFFF) becomes U+FFFD, which step 2 removes, exactly as
//!     BERT removes a literal U+FFFD: "caf\xE9 au lait" is tokenised as "caf au lait".
//!  2. cleaning: U+0000, U+FFFD and control, format and private-use characters (Cc, Cf, Co) are
//!     removed; whitespace becomes a space; CJK ideographs get a space on each side;
//!  3. accents stripped: canonical decomposition (NFD, with Hangul syllables split into jamo) and
//!     removal of non-spacing marks (Mn), then lower-casing (Unicode simple lowercase);
//!  4. split on whitespace; every punctuation character (ASCII punctuation or Unicode P*) is a
//!     word of its own;
//!  5. per word: greedy longest-match WordPiece with "##" continuation pieces; a word longer than
//!     100 characters or with no full cover by the vocabulary is one [UNK];
//!  6. [CLS] pieces... [SEP], truncated to at most `max_tokens` ids (the last ones dropped, [SEP]
//!     kept).
//! Tables are from Unicode 14.0; not covered: unassigned code points (kept, so their word becomes
//! [UNK]) and the 43 canonical decompositions into two spacing characters (some Indic vowel
//! signs and musical symbols, kept composed). Any byte string is accepted; nothing throws after
//! construction. Immutable after construction: safe to use from several threads.
class WordPieceTokenizer {
 public:
  //! Token id = index in `vocab`. Throws std::invalid_argument if [CLS], [SEP] or [UNK] is missing
  //! or a token appears twice.
  explicit WordPieceTokenizer(std::vector<std::string> vocab);

  //! Reads vocab.txt (one token per line, "\n" or "\r\n"). Throws std::runtime_error naming the
  //! file if it cannot be read, or as the constructor does.
  static WordPieceTokenizer from_file(const std::filesystem::path& vocab_file);

  //! Token ids of `text`: [CLS], its pieces, [SEP]; at most max(max_tokens, 2) ids.
  std::vector<int32_t> encode(std::string_view text, size_t max_tokens = kMaxTokens) const;

  //! Steps 1 to 4: the lower-cased, accent-stripped words and punctuation of `text`, in UTF-8.
  static std::vector<std::string> basic_tokenize(std::string_view text);

  const std::vector<std::string>& vocab() const { return vocab_; }
  int32_t cls_id() const { return cls_id_; }
  int32_t sep_id() const { return sep_id_; }
  int32_t unk_id() const { return unk_id_; }

  //! The model's maximum sequence length (position embeddings), special tokens included.
  static constexpr size_t kMaxTokens = 512;
  //! Words longer than this (in characters) become [UNK], as in BERT.
  static constexpr size_t kMaxCharsPerWord = 100;

 private:
  // Appends the pieces of one basic token to `ids`.
  void append_word_pieces(std::string_view word, std::vector<int32_t>& ids) const;
  // Id of `piece`, or -1.
  int32_t lookup(std::string_view piece) const;

  struct StringHash {
    using is_transparent = void;
    size_t operator()(std::string_view s) const { return std::hash<std::string_view>{}(s); }
  };

  std::vector<std::string> vocab_;
  std::unordered_map<std::string, int32_t, StringHash, std::equal_to<>> ids_;
  int32_t cls_id_ = -1;
  int32_t sep_id_ = -1;
  int32_t unk_id_ = -1;
};

}  // namespace lost3dsg
