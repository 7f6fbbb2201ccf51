#include "query/lexer.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>

namespace lost3dsg::query {

namespace {

bool is_ascii_digit(char c) { return c >= '0' && c <= '9'; }
bool is_ascii_alpha(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z'); }
char ascii_lower(char c) { return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c; }

//! One decoded UTF-8 character.
struct CodePoint {
  char32_t value = 0;
  std::size_t length = 0;  //!< 0: invalid sequence
};

CodePoint decode_utf8(std::string_view text, std::size_t at) {
  const auto byte = [&](std::size_t i) { return static_cast<unsigned char>(text[i]); };
  const unsigned char lead = byte(at);
  if (lead < 0x80) return {lead, 1};
  std::size_t length = 0;
  char32_t value = 0;
  char32_t minimum = 0;
  if ((lead & 0xE0) == 0xC0) {
    length = 2, value = lead & 0x1F, minimum = 0x80;
  } else if ((lead & 0xF0) == 0xE0) {
    length = 3, value = lead & 0x0F, minimum = 0x800;
  } else if ((lead & 0xF8) == 0xF0) {
    length = 4, value = lead & 0x07, minimum = 0x10000;
  } else {
    return {};
  }
  if (at + length > text.size()) return {};
  for (std::size_t i = 1; i < length; ++i) {
    if ((byte(at + i) & 0xC0) != 0x80) return {};
    value = (value << 6) | (byte(at + i) & 0x3F);
  }
  if (value < minimum || value > 0x10FFFF || (value >= 0xD800 && value <= 0xDFFF)) return {};
  return {value, length};
}

enum class CharClass { kSpace, kLetter, kApostrophe, kOther, kControl };

CharClass classify(char32_t c) {
  if (c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == ',') return CharClass::kSpace;
  if (c < 0x20 || c == 0x7F || (c >= 0x80 && c < 0xA0)) return CharClass::kControl;
  if (c < 0x80) {
    if (is_ascii_alpha(static_cast<char>(c))) return CharClass::kLetter;
    if (c == '\'') return CharClass::kApostrophe;
    return CharClass::kOther;
  }
  // Typographic spaces, the byte-order mark and typographic apostrophes; typographic quotes are
  // as foreign to the language as ASCII ones. Every other character is taken as a letter.
  if (c == 0xA0 || (c >= 0x2000 && c <= 0x200B) || c == 0x2028 || c == 0x2029 || c == 0x3000 ||
      c == 0xFEFF)
    return CharClass::kSpace;
  if (c == 0x2018 || c == 0x2019) return CharClass::kApostrophe;
  if (c == 0x201C || c == 0x201D || c == 0xAB || c == 0xBB) return CharClass::kOther;
  return CharClass::kLetter;
}

//! Units that may be glued to a number: "1.5m", "50cm", "5min". Not "d" or "w": "3d" is a word.
bool is_glued_unit(std::string_view word) {
  static constexpr std::array<std::string_view, 10> kUnits = {"m",   "cm",   "mm", "s",  "sec",
                                                              "min", "mins", "h",  "hr", "hrs"};
  for (std::string_view unit : kUnits)
    if (word == unit) return true;
  return false;
}

//! Digits with at most one inner '.', e.g. "12", "0.25".
bool is_decimal(std::string_view text) {
  if (text.empty() || !is_ascii_digit(text.front()) || !is_ascii_digit(text.back())) return false;
  int dots = 0;
  for (char c : text) {
    if (c == '.') {
      ++dots;
    } else if (!is_ascii_digit(c)) {
      return false;
    }
  }
  return dots <= 1;
}

Token make_number(std::string_view text, Span span) {
  Token token;
  token.kind = TokenKind::kNumber;
  token.text = std::string(text);
  token.span = span;
  const char* end = text.data() + text.size();
  std::from_chars(text.data(), end, token.number);
  if (text.find('.') == std::string_view::npos) {
    auto [ptr, error] = std::from_chars(text.data(), end, token.integer);
    token.is_integer = error == std::errc() && ptr == end;
  }
  if (!std::isfinite(token.number))
    throw QueryError("number '" + token.text + "' is too large", span);
  return token;
}

bool all_digits(std::string_view text, std::size_t count) {
  if (text.size() != count) return false;
  for (char c : text)
    if (!is_ascii_digit(c)) return false;
  return true;
}

int to_int(std::string_view digits) {
  int value = 0;
  for (char c : digits) value = value * 10 + (c - '0');
  return value;
}

//! Days from 1970-01-01 to the proleptic Gregorian date (H. Hinnant's days_from_civil).
std::int64_t days_from_civil(std::int64_t year, unsigned month, unsigned day) {
  year -= month <= 2;
  const std::int64_t era = (year >= 0 ? year : year - 399) / 400;
  const unsigned year_of_era = static_cast<unsigned>(year - era * 400);
  const unsigned day_of_year = (153 * (month + (month > 2 ? -3 : 9)) + 2) / 5 + day - 1;
  const unsigned day_of_era = year_of_era * 365 + year_of_era / 4 - year_of_era / 100 + day_of_year;
  return era * 146097 + static_cast<std::int64_t>(day_of_era) - 719468;
}

bool is_leap(int year) { return (year % 4 == 0 && year % 100 != 0) || year % 400 == 0; }

int days_in_month(int year, int month) {
  static constexpr std::array<int, 12> kDays = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  return month == 2 && is_leap(year) ? 29 : kDays[month - 1];
}

//! Whether the token run starting at a digit could be the date part of a timestamp.
bool looks_like_date(std::string_view text) {
  return text.size() >= 10 && all_digits(text.substr(0, 4), 4) && text[4] == '-';
}

}  // namespace

bool parse_iso8601(std::string_view text, double& unix_seconds) {
  if (text.size() < 10 || !all_digits(text.substr(0, 4), 4) || text[4] != '-' ||
      !all_digits(text.substr(5, 2), 2) || text[7] != '-' || !all_digits(text.substr(8, 2), 2))
    return false;
  const int year = to_int(text.substr(0, 4));
  const int month = to_int(text.substr(5, 2));
  const int day = to_int(text.substr(8, 2));
  if (month < 1 || month > 12 || day < 1 || day > days_in_month(year, month)) return false;
  double seconds = static_cast<double>(days_from_civil(year, month, day)) * 86400.0;
  std::string_view rest = text.substr(10);
  if (rest.empty()) {
    unix_seconds = seconds;
    return true;
  }
  if (rest.front() != 'T' && rest.front() != 't' && rest.front() != ' ') return false;
  rest.remove_prefix(1);
  if (rest.size() < 5 || !all_digits(rest.substr(0, 2), 2) || rest[2] != ':' ||
      !all_digits(rest.substr(3, 2), 2))
    return false;
  const int hour = to_int(rest.substr(0, 2));
  const int minute = to_int(rest.substr(3, 2));
  if (hour > 23 || minute > 59) return false;
  seconds += hour * 3600.0 + minute * 60.0;
  rest.remove_prefix(5);
  if (!rest.empty() && rest.front() == ':') {
    if (rest.size() < 3 || !all_digits(rest.substr(1, 2), 2)) return false;
    const int second = to_int(rest.substr(1, 2));
    if (second > 59) return false;
    seconds += second;
    rest.remove_prefix(3);
    if (!rest.empty() && rest.front() == '.') {
      std::size_t digits = 1;
      while (digits < rest.size() && is_ascii_digit(rest[digits])) ++digits;
      if (digits == 1 || digits > 10) return false;
      seconds +=
          to_int(rest.substr(1, digits - 1)) / std::pow(10.0, static_cast<double>(digits - 1));
      rest.remove_prefix(digits);
    }
  }
  if (rest.empty() || rest == "Z" || rest == "z") {
    unix_seconds = seconds;
    return true;
  }
  // Zone offset: +hh, +hhmm or +hh:mm; local time = UTC + offset.
  if (rest.front() != '+' && rest.front() != '-') return false;
  const double sign = rest.front() == '+' ? 1.0 : -1.0;
  rest.remove_prefix(1);
  int offset_minutes = 0;
  if (all_digits(rest, 2)) {
    offset_minutes = to_int(rest) * 60;
  } else if (all_digits(rest, 4)) {
    offset_minutes = to_int(rest.substr(0, 2)) * 60 + to_int(rest.substr(2, 2));
  } else if (rest.size() == 5 && rest[2] == ':' && all_digits(rest.substr(0, 2), 2) &&
             all_digits(rest.substr(3, 2), 2)) {
    offset_minutes = to_int(rest.substr(0, 2)) * 60 + to_int(rest.substr(3, 2));
  } else {
    return false;
  }
  if (offset_minutes > 18 * 60) return false;
  unix_seconds = seconds - sign * offset_minutes * 60.0;
  return true;
}

namespace {

// The number, timestamp or number-led word ("3rd", "10cm") at `at`, appended to `tokens`;
// returns where it ends.
std::size_t lex_number(std::string_view text, std::size_t at, std::vector<Token>& tokens) {
  // A run of number characters; a '.' counts only between digits ("12." ends a sentence).
  std::size_t end = at;
  while (end < text.size()) {
    const char d = text[end];
    if (d == '.') {
      if (end + 1 >= text.size() || !is_ascii_digit(text[end + 1])) break;
    } else if (!is_ascii_digit(d) && !is_ascii_alpha(d) && d != ':' && d != '+' && d != '-') {
      break;
    }
    ++end;
  }
  // "2026-12-13 10:00": a date, one space and a time are one timestamp.
  if (end - at == 10 && looks_like_date(text.substr(at, 10)) && end + 1 < text.size() &&
      text[end] == ' ' && is_ascii_digit(text[end + 1])) {
    std::size_t time_end = end + 1;
    while (time_end < text.size() &&
           (is_ascii_digit(text[time_end]) || is_ascii_alpha(text[time_end]) ||
            text[time_end] == ':' || text[time_end] == '+' || text[time_end] == '-' ||
            (text[time_end] == '.' && time_end + 1 < text.size() &&
             is_ascii_digit(text[time_end + 1]))))
      ++time_end;
    double ignored = 0;
    if (parse_iso8601(text.substr(at, time_end - at), ignored)) end = time_end;
  }
  const std::string_view run = text.substr(at, end - at);
  const Span span{at, run.size()};
  std::size_t number_end = 0;
  while (number_end < run.size() && (is_ascii_digit(run[number_end]) || run[number_end] == '.'))
    ++number_end;
  double stamp = 0;
  if (is_decimal(run)) {
    tokens.push_back(make_number(run, span));
  } else if (looks_like_date(run)) {
    if (!parse_iso8601(run, stamp))
      throw QueryError(
          "malformed time '" + std::string(run) + "' (expected e.g. 2026-12-13T10:00:00Z)", span);
    tokens.push_back({TokenKind::kTimestamp, std::string(run), stamp, false, 0, span});
  } else {
    std::string tail;
    bool alnum_tail = true;
    for (char d : run.substr(number_end)) {
      alnum_tail = alnum_tail && (is_ascii_alpha(d) || is_ascii_digit(d));
      tail += ascii_lower(d);
    }
    const std::string_view number = run.substr(0, number_end);
    if (is_decimal(number) && is_glued_unit(tail)) {
      tokens.push_back(make_number(number, Span{at, number.size()}));
      tokens.push_back({TokenKind::kWord, tail, 0, false, 0,
                        Span{at + number.size(), run.size() - number.size()}});
    } else if (alnum_tail && number.find('.') == std::string_view::npos) {
      std::string word;
      for (char d : run) word += ascii_lower(d);
      tokens.push_back({TokenKind::kWord, word, 0, false, 0, span});
    } else {
      throw QueryError("malformed number '" + std::string(run) + "'", span);
    }
  }
  return end;
}

// The word at `at` (a letter first), appended to `tokens`; returns where the next token may
// start.
std::size_t lex_word(std::string_view text, std::size_t at, std::vector<Token>& tokens) {
  // Letters and digits; '-', '_' and apostrophes only between them ("t-shirt", "what's").
  std::string word;
  std::size_t end = at;
  std::size_t last_letter_end = at;
  std::string pending;  // joiners not yet followed by a letter or digit
  while (end < text.size()) {
    const CodePoint next = decode_utf8(text, end);
    if (next.length == 0) break;
    const CharClass next_kind = classify(next.value);
    const char d = text[end];
    if (next_kind == CharClass::kLetter || (next.length == 1 && is_ascii_digit(d))) {
      word += pending;
      pending.clear();
      if (next.length == 1) {
        word += ascii_lower(d);
      } else {
        word += text.substr(end, next.length);
      }
      end += next.length;
      last_letter_end = end;
    } else if (next_kind == CharClass::kApostrophe || d == '-' || d == '_') {
      pending += next_kind == CharClass::kApostrophe ? '\'' : d;
      end += next.length;
    } else {
      break;
    }
  }
  tokens.push_back({TokenKind::kWord, word, 0, false, 0, Span{at, last_letter_end - at}});
  at = last_letter_end;
  // Trailing joiners ("kids' mug") are dropped.
  while (at < end) {
    const CodePoint joiner = decode_utf8(text, at);
    at += joiner.length;
  }
  return at;
}

}  // namespace

std::vector<Token> tokenize(std::string_view text) {
  if (text.size() > kMaxQueryBytes)
    throw QueryError("query is too long (" + std::to_string(text.size()) + " bytes; at most " +
                         std::to_string(kMaxQueryBytes) + ")",
                     Span{kMaxQueryBytes, text.size() - kMaxQueryBytes});
  std::vector<Token> tokens;
  std::size_t at = 0;
  while (at < text.size()) {
    const CodePoint point = decode_utf8(text, at);
    if (point.length == 0)
      throw QueryError("binary input refused: invalid UTF-8 at byte " + std::to_string(at),
                       Span{at, 1});
    const CharClass kind = classify(point.value);
    const Span here{at, point.length};
    if (kind == CharClass::kSpace) {
      at += point.length;
      continue;
    }
    if (kind == CharClass::kControl)
      throw QueryError("binary input refused: control character at byte " + std::to_string(at),
                       here);
    const char c = text[at];
    if (c == '?' || c == '!' || c == '.') {
      tokens.push_back({TokenKind::kEnd, std::string(1, c), 0, false, 0, here});
      ++at;
      continue;
    }
    if (is_ascii_digit(c)) {
      at = lex_number(text, at, tokens);
      continue;
    }
    if (kind == CharClass::kLetter) {
      at = lex_word(text, at, tokens);
      continue;
    }
    std::string shown(text.substr(at, point.length));
    throw QueryError("unexpected character '" + shown + "'", here);
  }
  tokens.push_back({TokenKind::kEnd, "", 0, false, 0, Span{text.size(), 0}});
  return tokens;
}

std::string format_error(std::string_view text, const QueryError& error) {
  // Refused input (too long or binary) is not echoed: the message says what is wrong.
  if (text.size() > kMaxQueryBytes) return std::string(error.what()) + "\n";
  std::string shown;
  std::size_t caret_column = 0;
  std::size_t caret_width = 0;
  const Span span = error.span();
  const std::size_t limit = text.size();
  std::size_t column = 0;
  for (std::size_t at = 0; at < limit;) {
    const CodePoint point = decode_utf8(text, at);
    const std::size_t length = point.length == 0 ? 1 : point.length;
    if (at == span.offset) caret_column = column;
    if (at >= span.offset && at < span.offset + span.length) ++caret_width;
    const bool printable = point.length > 0 && classify(point.value) != CharClass::kControl;
    if (printable && point.value != '\t' && point.value != '\n' && point.value != '\r') {
      shown += text.substr(at, length);
    } else {
      shown += printable ? ' ' : '?';
    }
    ++column;
    at += length;
  }
  if (span.offset >= limit) caret_column = column;
  std::string out = error.what();
  out += "\n  " + shown + "\n  " + std::string(caret_column, ' ') +
         std::string(std::max<std::size_t>(caret_width, 1), '^') + "\n";
  if (!error.suggestion().empty()) out += "did you mean: " + error.suggestion() + "\n";
  return out;
}

}  // namespace lost3dsg::query
