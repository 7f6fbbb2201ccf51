// query/lexer.h: splits query text into words, numbers, timestamps and end punctuation.
// Pure function of the text (no database, no locale); the grammar is in docs/query-language.md.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "query/error.h"

namespace lost3dsg::query {

//! Longest query text accepted, in bytes; longer input is refused before lexing.
inline constexpr std::size_t kMaxQueryBytes = 4096;

enum class TokenKind {
  kWord,       //!< letters (any UTF-8 letter), digits, '-' and '\'' inside; lower-cased ASCII
  kNumber,     //!< 12, 0.5 (no sign, no exponent)
  kTimestamp,  //!< ISO 8601: 2026-12-13, 2026-12-13T10:00, ...T10:00:00.5Z, ...T10:00+01:00
  kEnd,        //!< '?', '.' or '!' (only valid at the end) -- and the end of the text
};

struct Token {
  TokenKind kind = TokenKind::kEnd;
  std::string text;          //!< kWord: lower-cased; otherwise as written
  double number = 0;         //!< kNumber: its value; kTimestamp: Unix seconds (UTC if no zone)
  bool is_integer = false;   //!< kNumber: written without a fraction, fits std::int64_t
  std::int64_t integer = 0;  //!< kNumber with is_integer
  Span span;
};

//! Tokens of `text`, always ending with one kEnd token at the end of the text (punctuation
//! tokens are kEnd too, so "where is it? list rooms" fails in the parser, not here).
//! A number glued to a unit ("1.5m", "50cm", "5min") becomes a number and a word; other
//! words starting with a digit ("3d") stay words. Commas are separators.
//! Throws QueryError: text longer than kMaxQueryBytes, invalid UTF-8 or control characters
//! (binary input), characters outside the language (quotes, ';', '*', ...), malformed numbers
//! or timestamps (2026-13-40).
std::vector<Token> tokenize(std::string_view text);

//! Unix seconds of an ISO 8601 date-time ("2026-12-13T10:00:00Z"); false if malformed.
bool parse_iso8601(std::string_view text, double& unix_seconds);

}  // namespace lost3dsg::query
