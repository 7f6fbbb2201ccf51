// engine/export/tokens.h: how many tokens a language model's tokenizer makes of a text, without
// the tokenizer (none can be shipped or fetched): an estimate meant never to fall below the
// count of cl100k-style byte-pair tokenizers on our JSON, and a lower bound of that count, the
// two figures docs/planning.md ("Counting tokens") measures the margin with.
// Contract: both are pure functions of the bytes; both are additive over texts joined at a
// punctuation character (a JSON value's braces, brackets, quotes and commas), so the planner
// export can count its rooms one by one.
#pragma once

#include <cstddef>
#include <string_view>

namespace lost3dsg {

//! The estimate: a run of digits is one token per started three digits (cl100k has every string
//! of one to three digits as a token, and splits digits in threes), every punctuation or symbol
//! character and every byte outside ASCII one token, a run of ASCII letters one token per started
//! kLettersPerToken letters, a space
//! before a letter or punctuation nothing (the tokenizer joins it to what follows), any other
//! white space or control character one token.
std::size_t estimate_tokens(std::string_view text);

//! Letters of a run of ASCII letters that count as one token in estimate_tokens().
inline constexpr std::size_t kLettersPerToken = 6;

//! The number of pieces cl100k's pre-tokenizer splits `text` into (a contraction; a letter run
//! with the one other character before it; up to three digits; a run of punctuation with a space
//! before it; white space), bytes outside ASCII read as letters. The tokenizer turns each piece
//! into at least one token, so this never exceeds its count: the floor the estimate's margin is
//! measured from.
std::size_t pretoken_count(std::string_view text);

}  // namespace lost3dsg
