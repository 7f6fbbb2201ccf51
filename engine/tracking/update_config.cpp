#include "engine/tracking/update_config.h"

#include <fstream>
#include <stdexcept>

namespace lost3dsg {

NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(
    UpdateConfig, profile, weight_label, weight_colour, weight_material, weight_description,
    lsf_semantics, colour_metric, embedding_url, embedding_model, embedding_api_key_env,
    association, tau, paper_exploration_iou, paper_tracking_iou, paper_uncertain_distance, tau_near,
    near_min_agreement, tau_move, tau_recover, tau_move_description, move_min_label_similarity,
    moves_in_exploration, move_ambiguity_margin, weak_near_yields, near_gate, near_gate_per_size,
    spatial_weight, spawn_min_confidence, confirm_below_confidence, confirm_within,
    aggregate_attributes, label_only_place_iou, box_window, box_tolerance, visibility,
    paper_volume_near, paper_volume_far, occlusion, occlusion_margin, min_visible_fraction,
    depth_noise, seen_through_evidence, remove_after_misses, uncertain_remove_after_misses,
    seen_through_misses, recover_removed, reidentify, reidentify_description, reidentify_within,
    support_height_tolerance, support_labels)

UpdateConfig UpdateConfig::builtin(const std::string& profile) {
  UpdateConfig config;
  if (profile == "default") return config;
  if (profile == "paper") {
    config.profile = "paper";
    config.lsf_semantics = "paper";
    config.association = "paper";
    config.aggregate_attributes = false;
    config.box_window = 1;
    config.label_only_place_iou = 0;
    config.box_tolerance = 0;
    config.visibility = "paper_volume";
    config.occlusion = false;
    config.recover_removed = false;
    config.reidentify = false;
    config.confirm_below_confidence = 0;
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
  UpdateConfig config = merged.get<UpdateConfig>();
  config.validate();
  return config;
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

void UpdateConfig::validate() const {
  auto one_of = [](const std::string& key, const std::string& value,
                   std::initializer_list<const char*> allowed) {
    std::string list;
    for (const char* option : allowed) {
      if (value == option) return;
      list += std::string(list.empty() ? "" : ", ") + option;
    }
    throw std::invalid_argument("config key \"" + key + "\" is \"" + value + "\"; expected one of " +
                                list);
  };
  one_of("lsf_semantics", lsf_semantics, {"ours", "paper"});
  one_of("colour_metric", colour_metric, {"rgb", "cielab"});
  one_of("association", association, {"assignment", "paper"});
  one_of("visibility", visibility, {"frustum", "paper_volume"});
  if (!embedding_url.empty() && !embedding_url.starts_with("http://") &&
      !embedding_url.starts_with("https://")) {
    throw std::invalid_argument("config key \"embedding_url\" is \"" + embedding_url +
                                "\"; expected an http:// or https:// URL, or \"\" for the "
                                "offline model");
  }
  if (embedding_url.empty() != embedding_model.empty()) {
    throw std::invalid_argument(embedding_url.empty()
                                    ? "config key \"embedding_model\" is set without "
                                      "\"embedding_url\" (the offline model takes no name)"
                                    : "config key \"embedding_model\" must name the server's "
                                      "model when \"embedding_url\" is set");
  }
  if (confirm_within < 1) {
    throw std::invalid_argument("config key \"confirm_within\" must be at least 1 revision");
  }
  if (remove_after_misses < 1 || uncertain_remove_after_misses < 1) {
    throw std::invalid_argument("config keys \"remove_after_misses\" and "
                                "\"uncertain_remove_after_misses\" must be at least 1");
  }
  if (box_window < 1) {
    throw std::invalid_argument("config key \"box_window\" must be at least 1, not " +
                                std::to_string(box_window));
  }
  if (!(box_tolerance >= 0)) {
    throw std::invalid_argument("config key \"box_tolerance\" must be at least 0 metres, not " +
                                std::to_string(box_tolerance));
  }
  if (!(min_visible_fraction > 0 && min_visible_fraction <= 1)) {
    throw std::invalid_argument("config key \"min_visible_fraction\" must be in (0, 1], not " +
                                std::to_string(min_visible_fraction));
  }
  if (!(depth_noise > 0)) {
    throw std::invalid_argument("config key \"depth_noise\" must be above 0, not " +
                                std::to_string(depth_noise));
  }
  if (!(seen_through_evidence >= 0)) {
    throw std::invalid_argument("config key \"seen_through_evidence\" must be at least 0, not " +
                                std::to_string(seen_through_evidence));
  }
  if (reidentify_within < 0) {
    throw std::invalid_argument("config key \"reidentify_within\" must be at least 0, not " +
                                std::to_string(reidentify_within));
  }
  if (seen_through_misses < 1) {
    throw std::invalid_argument("config key \"seen_through_misses\" must be at least 1, not " +
                                std::to_string(seen_through_misses));
  }
}

LsfOptions lsf_options(const UpdateConfig& config) {
  LsfOptions options = config.lsf_semantics == "paper" ? LsfOptions::paper() : LsfOptions::ours();
  options.weights = {config.weight_label, config.weight_colour, config.weight_material,
                     config.weight_description};
  options.colour_metric =
      config.colour_metric == "cielab" ? ColourMetric::ciede2000 : ColourMetric::rgb_euclidean;
  return options;
}

VisibilityRule visibility_rule(const UpdateConfig& config) {
  return {config.occlusion_margin, config.min_visible_fraction, config.depth_noise,
          config.seen_through_evidence};
}

}  // namespace lost3dsg
