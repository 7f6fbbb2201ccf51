// fuzz/query_parser_fuzz.cpp: libFuzzer target for the query lexer and parser (query/).
// Properties checked on every input: no crash, no hang, no sanitizer report; every rejection is a
// QueryError whose caret message can be formatted; every accepted query prints a canonical text
// that parses again and prints the same text (the round trip the documentation promises).
// Built as the target query_parser_fuzz and run by ctest (fuzz_query_parser) when clang is
// installed; by hand: docs/query-language.md, "Tests, golden files and fuzzing".
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "query/ast.h"
#include "query/lexer.h"
#include "query/parser.h"

namespace {

[[noreturn]] void broken(const char* what, const std::string& first, const std::string& second) {
  std::fprintf(stderr, "%s\n  first:  %s\n  second: %s\n", what, first.c_str(), second.c_str());
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace lost3dsg::query;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  std::string canonical;
  try {
    canonical = to_string(parse(text));
  } catch (const QueryError& error) {
    const std::string message = format_error(text, error);
    if (message.empty() || error.span().offset > text.size()) broken("bad error", message, "");
    return 0;
  }
  try {
    const std::string again = to_string(parse(canonical));
    if (again != canonical) broken("canonical text does not round-trip", canonical, again);
  } catch (const QueryError& error) {
    broken("canonical text does not parse", canonical, error.what());
  }
  return 0;
}
