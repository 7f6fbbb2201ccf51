#include "engine/update_config.h"

#include <fstream>
#include <stdexcept>

namespace lost3dsg {

NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(UpdateConfig, profile, placeholder_match_distance,
                                   support_height_tolerance, support_labels)

UpdateConfig UpdateConfig::builtin(const std::string& profile) {
  UpdateConfig config;
  if (profile == "default") return config;
  if (profile == "paper") {
    config.profile = "paper";
    return config;
  }
  throw std::invalid_argument("unknown profile \"" + profile + "\" (known: default, paper)");
}

UpdateConfig UpdateConfig::with_overrides(UpdateConfig base, const nlohmann::json& overrides) {
  if (!overrides.is_object()) throw std::invalid_argument("config must be a JSON object");
  nlohmann::json merged = base.to_json();
  for (const auto& [key, value] : overrides.items()) {
    if (!merged.contains(key)) throw std::invalid_argument("unknown config key \"" + key + "\"");
    if (merged[key].type() != value.type() && !(merged[key].is_number() && value.is_number())) {
      throw std::invalid_argument("config key \"" + key + "\" must be " +
                                  std::string(merged[key].type_name()) + ", not " +
                                  value.type_name());
    }
    merged[key] = value;
  }
  return merged.get<UpdateConfig>();
}

UpdateConfig UpdateConfig::load(const std::string& profile,
                                const std::filesystem::path& config_file) {
  UpdateConfig config = builtin(profile);
  if (config_file.empty()) return config;
  std::ifstream in(config_file);
  if (!in) throw std::runtime_error(config_file.string() + ": cannot read config file");
  nlohmann::json overrides;
  try {
    overrides = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& error) {
    throw std::runtime_error(config_file.string() + ": not valid JSON: " + error.what());
  }
  try {
    return with_overrides(config, overrides);
  } catch (const std::exception& error) {
    throw std::runtime_error(config_file.string() + ": " + error.what());
  }
}

nlohmann::json UpdateConfig::to_json() const { return *this; }

}  // namespace lost3dsg
