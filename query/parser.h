// query/parser.h: recursive-descent parser from query text to the AST (query/ast.h), following
// the grammar of docs/query-language.md. Deterministic, no database access.
#pragma once

#include <string_view>
#include <vector>

#include "query/ast.h"

namespace lost3dsg::query {

//! Most places one phrase may chain ("the mug on the tray on the table in the kitchen" is 3).
inline constexpr int kMaxPlaceDepth = 8;

//! Parses one query. Case-insensitive; determiners ("the", "a", ...), "please", a polite
//! opening ("can you", "tell me") and end punctuation are tolerated.
//! Throws QueryError pointing at the offending word, with the nearest valid query as
//! suggestion when one can be built (misspelt keyword, missing verb, missing relation).
Query parse(std::string_view text);

//! Parses a bare time reference, as the shell's `.at` takes it: "12" or "revision 12", "seq 40",
//! "2026-12-13T10:00:00Z", "time 1765650000", "5 minutes ago", "head". Throws QueryError.
TimeRef parse_time_reference(std::string_view text);

//! One example per form and variant, as listed in `.help` and the documentation.
const std::vector<std::string_view>& example_queries();

//! Levenshtein distance between two short words (bytes).
std::size_t edit_distance(std::string_view a, std::string_view b);

}  // namespace lost3dsg::query
