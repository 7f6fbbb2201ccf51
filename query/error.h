// query/error.h: the error of a query that cannot be lexed, parsed or answered, with the place
// in the text it points at and, when one is near, the form the user probably meant.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>

namespace lost3dsg::query {

//! A byte range of the query text.
struct Span {
  std::size_t offset = 0;  //!< first byte
  std::size_t length = 0;  //!< bytes; 0 points between two bytes (e.g. at the end of the text)
};

//! Thrown by the lexer, the parser and the planner for input that ends the query. what() is the
//! message alone; format_error() adds the text with a caret line and the suggestion.
class QueryError : public std::runtime_error {
 public:
  QueryError(const std::string& message, Span span, std::string suggestion = {})
      : std::runtime_error(message), span_(span), suggestion_(std::move(suggestion)) {}
  //! The offending part of the query text.
  Span span() const { return span_; }
  //! A corrected or nearest valid query, or empty.
  const std::string& suggestion() const { return suggestion_; }

 private:
  Span span_;
  std::string suggestion_;
};

//! "<message>\n  <text>\n  <caret line>\n[did you mean: <suggestion>]\n" (newline-terminated).
//! Control characters in `text` are shown as '?' so that the caret stays aligned.
std::string format_error(std::string_view text, const QueryError& error);

}  // namespace lost3dsg::query
