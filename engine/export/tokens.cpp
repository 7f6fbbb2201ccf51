#include "engine/export/tokens.h"

namespace lost3dsg {

namespace {

bool is_letter(unsigned char c) { return (c | 0x20) >= 'a' && (c | 0x20) <= 'z'; }
bool is_digit(unsigned char c) { return c >= '0' && c <= '9'; }
bool is_space(unsigned char c) { return c == ' ' || (c >= '\t' && c <= '\r'); }
bool is_newline(unsigned char c) { return c == '\n' || c == '\r'; }
//! A letter for the pre-tokenizer: bytes outside ASCII are taken for letters (most are).
bool is_wide_letter(unsigned char c) { return is_letter(c) || c >= 0x80; }
//! Punctuation, symbols and control characters; not NUL, which at() returns past the end.
bool is_punctuation(unsigned char c) {
  return c != 0 && !is_wide_letter(c) && !is_digit(c) && !is_space(c);
}

unsigned char at(std::string_view text, std::size_t i) {
  return i < text.size() ? static_cast<unsigned char>(text[i]) : 0;
}

//! The length of a contraction ('s 't 're 've 'm 'll 'd, any case) at `i`, or 0.
std::size_t contraction(std::string_view text, std::size_t i) {
  if (at(text, i) != '\'') return 0;
  const auto lower = [&](std::size_t k) { return static_cast<char>(at(text, i + k) | 0x20); };
  const char a = lower(1), b = lower(2);
  if ((a == 'r' && b == 'e') || (a == 'v' && b == 'e') || (a == 'l' && b == 'l')) return 3;
  if (a == 's' || a == 't' || a == 'm' || a == 'd') return 2;
  return 0;
}

}  // namespace

std::size_t estimate_tokens(std::string_view text) {
  std::size_t tokens = 0;
  for (std::size_t i = 0; i < text.size();) {
    const unsigned char c = at(text, i);
    if (is_letter(c)) {
      std::size_t end = i;
      while (is_letter(at(text, end))) ++end;
      tokens += (end - i + kLettersPerToken - 1) / kLettersPerToken;
      i = end;
      continue;
    }
    if (is_digit(c)) {  // cl100k has every string of one to three digits as one token
      std::size_t end = i;
      while (is_digit(at(text, end))) ++end;
      tokens += (end - i + 2) / 3;
      i = end;
      continue;
    }
    const unsigned char next = at(text, i + 1);
    if (c == ' ' && (is_letter(next) || is_punctuation(next))) {
      ++i;
      continue;
    }
    ++tokens;  // punctuation, a byte outside ASCII, other white space
    ++i;
  }
  return tokens;
}

std::size_t pretoken_count(std::string_view text) {
  std::size_t pieces = 0;
  for (std::size_t i = 0; i < text.size(); ++pieces) {
    const unsigned char c = at(text, i);
    if (const std::size_t length = contraction(text, i)) {
      i += length;
    } else if (is_wide_letter(c) ||
               (!is_newline(c) && !is_digit(c) && is_wide_letter(at(text, i + 1)))) {
      i += is_wide_letter(c) ? 0 : 1;
      while (is_wide_letter(at(text, i))) ++i;
    } else if (is_digit(c)) {
      for (std::size_t n = 0; n < 3 && is_digit(at(text, i)); ++n) ++i;
    } else if (is_punctuation(c) || (c == ' ' && is_punctuation(at(text, i + 1)))) {
      i += c == ' ' ? 1 : 0;
      while (is_punctuation(at(text, i))) ++i;
      while (is_newline(at(text, i))) ++i;
    } else {  // white space: all of it, but the last space before a word goes with the word
      std::size_t end = i + 1;  // at least this character (a NUL is a piece of its own)
      while (is_space(at(text, end))) ++end;
      i = end - i > 1 && end < text.size() && at(text, end - 1) == ' ' ? end - 1 : end;
    }
  }
  return pieces;
}

}  // namespace lost3dsg
