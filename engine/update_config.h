// engine/update_config.h: every threshold of the scene update in one struct, with the built-in
// profiles ("default", "paper") and JSON overrides (--config FILE).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace lost3dsg {

struct UpdateConfig {
  std::string profile = "default";  //!< the built-in profile these values started from

  //! Placeholder association (until the Scene Update Module lands): a detection updates the
  //! nearest live node of the same layer and label whose box centre is within this distance.
  double placeholder_match_distance = 0.5;  //!< metres

  //! Hierarchy: an object rests on a surface when its bottom is within this height of the
  //! surface's top and their footprints overlap.
  double support_height_tolerance = 0.1;  //!< metres
  //! Labels that make a detection without a layer a supporting surface.
  std::vector<std::string> support_labels = {"table", "desk", "shelf", "counter", "countertop",
                                             "cabinet", "dresser", "nightstand", "bench",
                                             "sideboard", "workbench", "coffee table"};

  //! A built-in profile by name; throws std::invalid_argument listing the known names.
  static UpdateConfig builtin(const std::string& profile);
  //! `base` with the fields present in `overrides` replaced; unknown keys are an error that
  //! names the key (a typo must not silently keep a default).
  static UpdateConfig with_overrides(UpdateConfig base, const nlohmann::json& overrides);
  //! builtin(profile), then the overrides of a JSON file if `config_file` is not empty.
  static UpdateConfig load(const std::string& profile, const std::filesystem::path& config_file);

  nlohmann::json to_json() const;
};

}  // namespace lost3dsg
