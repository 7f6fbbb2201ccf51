// engine/base/text.h: the one definition of how attribute text is cut into words (internal).
// Words are runs of bytes between separators: white space, '_' and the punctuation
// , ; : / \ | ( ) [ ] { } < > " ! ? & + * # = ~ ` ^ @ $ %. '-', '\'' and '.' stay inside words
// ("t-shirt", "robin's") but are trimmed from their ends. Bytes >= 0x80 (UTF-8) are word bytes.
// Only ASCII letters change case. All functions are pure and thread-safe.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace lost3dsg::text {

//! `s` with ASCII letters lower-cased; other bytes unchanged.
std::string ascii_lower(std::string_view s);
//! True when `s` has an ASCII upper-case letter.
bool has_ascii_upper(std::string_view s);
//! `s` without leading and trailing white space.
std::string_view trim(std::string_view s);
//! The words of `s`, in order, as views into `s`.
std::vector<std::string_view> words(std::string_view s);
//! The words of `s`, lower-cased, joined by single spaces: the canonical form of an attribute.
std::string canonical(std::string_view s);

//! Length of the UTF-8 sequence that starts at s[at]: 1 for ASCII, 2 to 4 for a well-formed
//! sequence, 0 for a byte that starts none (a continuation byte, an overlong form, a surrogate, a
//! code point above U+10FFFF, or a sequence cut short by the end of `s`). `at` < s.size().
std::size_t utf8_length(std::string_view s, std::size_t at);

//! `s` safe to print on a terminal: every control character (C0, DEL, and the C1 range U+0080 to
//! U+009F as UTF-8 writes it), which could move the cursor, retitle the window or hide text,
//! becomes visible as `\xHH` (C1: `\u0080` ...); '\n' too unless `keep_newlines`. Other bytes,
//! UTF-8 included, are unchanged: text of stored labels, descriptions and error messages goes
//! through this before it reaches a person, never into JSON (which escapes them itself).
std::string printable(std::string_view s, bool keep_newlines = false);

}  // namespace lost3dsg::text
