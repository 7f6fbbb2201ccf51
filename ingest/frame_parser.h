// ingest/frame_parser.h: one JSON Lines line of docs/ingest-format.md -> a validated, typed
// InputLine. Contract: every rule of docs/ingest-format.md's rejection rules is checked; the first
// violation is returned as an InputError naming the line, the field (a path such as
// "detections[2].max") and the value. Unknown fields are ignored. Never throws on any input.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <variant>

#include "engine/base/frame.h"
#include "engine/perception/perception.h"

namespace lost3dsg {

struct InputError {
  std::int64_t line_no = 0;
  std::string field;    //!< JSON path of the offending field; empty when the line itself is bad
  std::string value;    //!< the offending value as JSON, shortened
  std::string message;  //!< what is wrong
  //! "line 12: detections[0].max: max < min (value: [1,2,0])"
  std::string to_string() const;
};

struct ParseContext {
  std::int64_t line_no = 0;
  std::filesystem::path base_dir;   //!< folder against which image paths are resolved
  InputLimits limits;               //!< bounds on what the line may hold (config "input")
  perception::Settings perception;  //!< how masks become boxes (docs/perception.md)
};

//! An attribute's value as the format reads it (colour, material, description): trimmed;
//! nullopt when that leaves "" or "unknown" (any case), which mean missing.
std::optional<std::string> known_attribute(const std::string& text);

//! Parses and validates one line.
std::variant<InputLine, InputError> parse_line(std::string_view text, const ParseContext& context);

}  // namespace lost3dsg
