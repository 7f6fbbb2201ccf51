// tests/support/json_schema.h: validates JSON against the subset of JSON Schema (2020-12) our
// schemas in docs/ use, so that the tests read the schema file itself and the two cannot drift:
// $ref (to "#/$defs/NAME"), type (a name or a list; "integer" is a number written without a
// fraction), const, enum, minimum, properties, required, additionalProperties (false or a schema),
// items, prefixItems, minItems, maxItems. A keyword outside the subset is itself an error, so a
// schema that grows past it fails loudly instead of passing unchecked.
#pragma once

#include <algorithm>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace lost3dsg::testing {

class SchemaValidator {
 public:
  explicit SchemaValidator(nlohmann::json schema) : root_(std::move(schema)) {}

  //! Every violation, each as "PATH: what", empty when `value` is valid.
  std::vector<std::string> errors(const nlohmann::json& value) const {
    std::vector<std::string> found;
    check(root_, value, "$", found);
    return found;
  }

 private:
  static bool has_type(const nlohmann::json& value, const std::string& type) {
    if (type == "integer") return value.is_number_integer();
    if (type == "number") return value.is_number();
    if (type == "string") return value.is_string();
    if (type == "boolean") return value.is_boolean();
    if (type == "null") return value.is_null();
    if (type == "array") return value.is_array();
    if (type == "object") return value.is_object();
    return false;
  }

  void check(const nlohmann::json& schema, const nlohmann::json& value, const std::string& path,
             std::vector<std::string>& found) const {
    static const std::set<std::string> kKnown = {
        "$schema", "$id",         "title",    "$defs",      "$ref",     "type",
        "const",   "enum",        "minimum",  "properties", "required", "additionalProperties",
        "items",   "prefixItems", "minItems", "maxItems"};
    for (const auto& [keyword, ignored] : schema.items())
      if (!kKnown.count(keyword))
        found.push_back(path + ": schema keyword " + keyword + " unknown");
    if (schema.contains("$ref")) {
      const std::string ref = schema["$ref"];
      check(root_.at("$defs").at(ref.substr(std::string("#/$defs/").size())), value, path, found);
    }
    if (schema.contains("type")) {
      const nlohmann::json types =
          schema["type"].is_array() ? schema["type"] : nlohmann::json::array({schema["type"]});
      bool any = false;
      for (const auto& type : types) any = any || has_type(value, type.get<std::string>());
      if (!any) found.push_back(path + ": " + value.dump() + " is not of type " + types.dump());
    }
    if (schema.contains("const") && value != schema["const"])
      found.push_back(path + ": " + value.dump() + " is not " + schema["const"].dump());
    if (schema.contains("enum") &&
        std::find(schema["enum"].begin(), schema["enum"].end(), value) == schema["enum"].end())
      found.push_back(path + ": " + value.dump() + " is none of " + schema["enum"].dump());
    if (schema.contains("minimum") && value.is_number() && value < schema["minimum"])
      found.push_back(path + ": " + value.dump() + " is below " + schema["minimum"].dump());
    if (value.is_object()) check_object(schema, value, path, found);
    if (value.is_array()) check_array(schema, value, path, found);
  }

  void check_object(const nlohmann::json& schema, const nlohmann::json& value,
                    const std::string& path, std::vector<std::string>& found) const {
    for (const auto& name : schema.value("required", nlohmann::json::array()))
      if (!value.contains(name)) found.push_back(path + ": member " + name.dump() + " missing");
    const nlohmann::json properties = schema.value("properties", nlohmann::json::object());
    for (const auto& [name, member] : value.items()) {
      if (properties.contains(name)) {
        check(properties[name], member, path + "." + name, found);
      } else if (schema.contains("additionalProperties")) {
        const nlohmann::json& extra = schema["additionalProperties"];
        if (extra.is_boolean() && !extra.get<bool>()) {
          found.push_back(path + ": member \"" + name + "\" not allowed");
        } else if (extra.is_object()) {
          check(extra, member, path + "." + name, found);
        }
      }
    }
  }

  void check_array(const nlohmann::json& schema, const nlohmann::json& value,
                   const std::string& path, std::vector<std::string>& found) const {
    const std::size_t size = value.size();
    if (schema.contains("minItems") && size < schema["minItems"].get<std::size_t>())
      found.push_back(path + ": " + std::to_string(size) + " items, fewer than minItems");
    if (schema.contains("maxItems") && size > schema["maxItems"].get<std::size_t>())
      found.push_back(path + ": " + std::to_string(size) + " items, more than maxItems");
    const nlohmann::json prefix = schema.value("prefixItems", nlohmann::json::array());
    for (std::size_t i = 0; i < size; ++i) {
      const std::string at = path + "[" + std::to_string(i) + "]";
      if (i < prefix.size()) {
        check(prefix[i], value[i], at, found);
      } else if (schema.contains("items")) {
        check(schema["items"], value[i], at, found);
      }
    }
  }

  nlohmann::json root_;
};

}  // namespace lost3dsg::testing
