// engine/base/text.cpp: word splitting and case folding for attribute text.
#include "engine/base/text.h"

#include <cstring>

namespace lost3dsg::text {

namespace {

bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v';
}

bool is_separator(char c) {
  return is_space(c) || c == '_' || (c != '\0' && std::strchr(",;:/\\|()[]{}<>\"!?&+*#=~`^@$%", c));
}

bool is_trimmed_edge(char c) { return c == '-' || c == '\'' || c == '.'; }

}  // namespace

std::string ascii_lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  }
  return out;
}

bool has_ascii_upper(std::string_view s) {
  for (char c : s) {
    if (c >= 'A' && c <= 'Z') return true;
  }
  return false;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> words(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && is_separator(s[i])) ++i;
    std::size_t end = i;
    while (end < s.size() && !is_separator(s[end])) ++end;
    std::string_view word = s.substr(i, end - i);
    while (!word.empty() && is_trimmed_edge(word.front())) word.remove_prefix(1);
    while (!word.empty() && is_trimmed_edge(word.back())) word.remove_suffix(1);
    if (!word.empty()) out.push_back(word);
    i = end;
  }
  return out;
}

std::string canonical(std::string_view s) {
  std::string out;
  for (std::string_view word : words(s)) {
    if (!out.empty()) out += ' ';
    out += word;
  }
  return ascii_lower(out);
}

std::string printable(std::string_view s, bool keep_newlines) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    const auto byte = static_cast<unsigned char>(s[i]);
    const bool c1 = byte == 0xC2 && i + 1 < s.size() &&
                    static_cast<unsigned char>(s[i + 1]) >= 0x80 &&
                    static_cast<unsigned char>(s[i + 1]) <= 0x9F;
    if (c1) {
      const auto code = static_cast<unsigned char>(s[++i]);
      out += "\\u00";
      out += kHex[code >> 4];
      out += kHex[code & 0xF];
    } else if ((byte < 0x20 && !(keep_newlines && byte == '\n')) || byte == 0x7F) {
      out += "\\x";
      out += kHex[byte >> 4];
      out += kHex[byte & 0xF];
    } else {
      out += static_cast<char>(byte);
    }
  }
  return out;
}

std::size_t utf8_length(std::string_view s, std::size_t at) {
  const auto byte = [&](std::size_t i) { return static_cast<unsigned char>(s[i]); };
  const unsigned char lead = byte(at);
  if (lead < 0x80) return 1;
  std::size_t length = lead < 0xC2 ? 0 : lead < 0xE0 ? 2 : lead < 0xF0 ? 3 : lead < 0xF5 ? 4 : 0;
  if (length == 0 || at + length > s.size()) return 0;
  for (std::size_t i = 1; i < length; ++i)
    if ((byte(at + i) & 0xC0) != 0x80) return 0;
  const unsigned char second = byte(at + 1);
  if ((lead == 0xE0 && second < 0xA0) || (lead == 0xED && second > 0x9F) ||  // overlong, surrogate
      (lead == 0xF0 && second < 0x90) || (lead == 0xF4 && second > 0x8F))    // overlong, > U+10FFFF
    return 0;
  return length;
}

}  // namespace lost3dsg::text
