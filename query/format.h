// query/format.h: an Answer as JSON (for programs; docs/export-format.md "Query results", the
// other forms in docs/query-language.md) or as an aligned table (for people). Both are pure
// functions of the Answer: deterministic, no wall-clock values.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "query/answer.h"

namespace lost3dsg::query {

//! {"query", "canonical", "form", "scorer", "revision", "seq", "stamp", "results": [...], ...}.
nlohmann::json to_json(const Answer& answer);

//! A header line naming the revision, then one aligned table (or one block per node for history
//! and why), then notes (the place's anchors, words that fitted nothing). Ends with a newline.
std::string to_table(const Answer& answer);

//! Left-aligned columns separated by two spaces, each line prefixed by `indent`; widths count
//! UTF-8 characters; trailing spaces trimmed.
std::string render_table(const std::vector<std::string>& header,
                         const std::vector<std::vector<std::string>>& rows,
                         const std::string& indent = "");

//! "2026-12-13T10:00:00Z" (fraction of a second kept when there is one).
std::string format_stamp(double unix_seconds);

}  // namespace lost3dsg::query
