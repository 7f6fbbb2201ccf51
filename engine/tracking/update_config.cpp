#include "engine/tracking/update_config.h"

#include <algorithm>
#include <array>
#include <fstream>
#include <stdexcept>
#include <utility>

#include "engine/embedding/http_encoder.h"

namespace lost3dsg {

using nlohmann::json;

namespace {

// The config's names of an enum's values, or of a variant's alternatives, in their order.
constexpr std::array<std::string_view, 2> kSemantics = {"ours", "paper"};
constexpr std::array<std::string_view, 2> kColourMetrics = {"rgb", "cielab"};
constexpr std::array<std::string_view, 2> kAssociations = {"assignment", "paper"};
constexpr std::array<std::string_view, 2> kAbsences = {"frustum", "paper_volume"};

// Every key of the flat format (the first one: an object of these keys, one per option) and the
// option it names in the nested one.
constexpr UpdateConfig::FlatAlias kFlatAliases[] = {
    {"profile", "/profile"},
    {"weight_label", "/lsf/weights/label"},
    {"weight_colour", "/lsf/weights/colour"},
    {"weight_material", "/lsf/weights/material"},
    {"weight_description", "/lsf/weights/description"},
    {"lsf_semantics", "/lsf/semantics"},
    {"colour_metric", "/lsf/colour_metric"},
    {"embedding_url", "/models/embedding_url"},
    {"embedding_model", "/models/embedding_model"},
    {"embedding_api_key_env", "/models/embedding_api_key_env"},
    {"vision_url", "/models/vision_url"},
    {"vision_model", "/models/vision_model"},
    {"vision_api_key_env", "/models/vision_api_key_env"},
    {"association", "/association/kind"},
    {"tau", "/association/tau"},
    {"paper_exploration_iou", "/association/exploration_iou"},
    {"paper_tracking_iou", "/association/tracking_iou"},
    {"paper_uncertain_distance", "/association/uncertain_distance"},
    {"tau_near", "/match/tau_near"},
    {"near_min_agreement", "/association/near_min_agreement"},
    {"tau_move", "/association/tau_move"},
    {"tau_recover", "/match/tau_recover"},
    {"tau_move_description", "/match/tau_move_description"},
    {"move_min_label_similarity", "/match/move_min_label_similarity"},
    {"moves_in_exploration", "/association/moves_in_exploration"},
    {"move_ambiguity_margin", "/match/move_ambiguity_margin"},
    {"weak_near_yields", "/association/weak_near_yields"},
    {"near_gate", "/match/near_gate"},
    {"near_gate_per_size", "/match/near_gate_per_size"},
    {"spatial_weight", "/association/spatial_weight"},
    {"spawn_min_confidence", "/association/spawn_min_confidence"},
    {"confirm_below_confidence", "/confirmation/below_confidence"},
    {"confirm_within", "/confirmation/within"},
    {"aggregate_attributes", "/attributes/aggregate"},
    {"label_only_place_iou", "/association/label_only_place_iou"},
    {"box_window", "/box/window"},
    {"box_tolerance", "/box/tolerance"},
    {"visibility", "/absence/kind"},
    {"paper_volume_near", "/absence/near"},
    {"paper_volume_far", "/absence/far"},
    {"occlusion", "/view/occlusion"},
    {"occlusion_margin", "/view/occlusion_margin"},
    {"min_visible_fraction", "/view/min_visible_fraction"},
    {"depth_noise", "/view/depth_noise"},
    {"seen_through_evidence", "/view/seen_through_evidence"},
    {"remove_after_misses", "/absence/remove_after_misses"},
    {"uncertain_remove_after_misses", "/absence/uncertain_remove_after_misses"},
    {"seen_through_misses", "/absence/seen_through_misses"},
    {"recover_removed", "/association/recover_removed"},
    {"reidentify", "/reidentify/enabled"},
    {"reidentify_description", "/reidentify/description"},
    {"reidentify_within", "/reidentify/within"},
    {"support_height_tolerance", "/hierarchy/support_height_tolerance"},
    {"support_labels", "/hierarchy/support_labels"},
    {"max_detections", "/input/max_detections"},
    {"max_text_bytes", "/input/max_text_bytes"},
    {"max_object_size", "/input/max_object_size"},
    {"max_surface_size", "/input/max_surface_size"},
    {"mask_erode_pixels", "/perception/erode_pixels"},
    {"mask_voxel_size", "/perception/voxel_size"},
    {"mask_outlier_neighbours", "/perception/outlier_neighbours"},
    {"mask_outlier_deviations", "/perception/outlier_deviations"},
    {"mask_cluster_gap", "/perception/cluster_gap"},
    {"mask_support_layer", "/perception/support_layer"},
    {"mask_min_points", "/perception/min_points"},
    {"mask_colour_clusters", "/perception/colour_clusters"},
};

const UpdateConfig::FlatAlias* alias_with_key(std::string_view key) {
  for (const UpdateConfig::FlatAlias& alias : kFlatAliases) {
    if (alias.key == key) return &alias;
  }
  return nullptr;
}

// `"box.window" ("box_window")`: an option's nested key and its flat one, for messages.
std::string key_name(std::string_view pointer) {
  std::string dotted(pointer.substr(1));
  std::replace(dotted.begin(), dotted.end(), '/', '.');
  for (const UpdateConfig::FlatAlias& alias : kFlatAliases) {
    if (alias.pointer == pointer) return "\"" + dotted + "\" (\"" + std::string(alias.key) + "\")";
  }
  return "\"" + dotted + "\"";
}

// The position of `value` among `names`; throws naming `key` (as written) and the names.
std::size_t index_of(std::span<const std::string_view> names, const json& value,
                     const std::string& key) {
  const std::string text = value.get<std::string>();
  std::string list;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (text == names[i]) return i;
    list += std::string(i ? ", " : "") + std::string(names[i]);
  }
  throw std::invalid_argument("config key " + key + " is \"" + text + "\"; expected one of " +
                              list);
}

// The paper profile's values of each alternative, chosen or not: a paper config that chooses our
// association gets the paper's values of it.
void paper_profile(OursAssociation& ours) {
  ours.label_only_place_iou = 0;
  ours.recover_removed = false;
}
void paper_profile(PaperAssociation&) {}
void paper_profile(FrustumAbsence&) {}
void paper_profile(PaperVolumeAbsence&) {}

template <typename Alternative>
Alternative of_profile(std::string_view profile) {
  Alternative alternative;
  if (profile == "paper") paper_profile(alternative);
  return alternative;
}

// Alternative `index` of Variant, with the values `profile` gives it (an unknown profile: the
// defaults).
template <typename Variant, std::size_t I = 0>
Variant alternative(std::size_t index, std::string_view profile) {
  if constexpr (I + 1 < std::variant_size_v<Variant>) {
    if (index != I) return alternative<Variant, I + 1>(index, profile);
  }
  return of_profile<std::variant_alternative_t<I, Variant>>(profile);
}

template <typename Variant>
void variant_to_json(json& j, const Variant& variant, std::span<const std::string_view> kinds) {
  std::visit([&](const auto& chosen) { j = chosen; }, variant);
  j["kind"] = kinds[variant.index()];
}

template <typename Variant>
void variant_from_json(const json& j, Variant& variant, std::span<const std::string_view> kinds,
                       std::string_view pointer) {
  variant = alternative<Variant>(index_of(kinds, j.at("kind"), key_name(pointer)), "");
  std::visit([&](auto& chosen) { j.get_to(chosen); }, variant);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// JSON of the groups (ADL finds these beside the types).

void to_json(json& j, LsfSemantics semantics) { j = to_string(semantics); }
void from_json(const json& j, LsfSemantics& semantics) {
  semantics = static_cast<LsfSemantics>(index_of(kSemantics, j, key_name("/lsf/semantics")));
}
void to_json(json& j, ColourMetric metric) { j = to_string(metric); }
void from_json(const json& j, ColourMetric& metric) {
  metric = static_cast<ColourMetric>(index_of(kColourMetrics, j, key_name("/lsf/colour_metric")));
}

NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(LsfWeights, label, colour, material, description)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(LsfConfig, weights, semantics, colour_metric)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(MatchConfig, near_gate, near_gate_per_size, tau_near,
                                   tau_recover, tau_move_description, move_min_label_similarity,
                                   move_ambiguity_margin)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(OursAssociation, tau_move, near_min_agreement,
                                   moves_in_exploration, weak_near_yields, spatial_weight,
                                   spawn_min_confidence, label_only_place_iou, recover_removed)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(PaperAssociation, tau, exploration_iou, tracking_iou,
                                   uncertain_distance)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(BoxConfig, window, tolerance)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(AttributesConfig, aggregate)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(ConfirmationConfig, below_confidence, within)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(ViewConfig, occlusion, occlusion_margin, min_visible_fraction,
                                   depth_noise, seen_through_evidence)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(FrustumAbsence, remove_after_misses,
                                   uncertain_remove_after_misses, seen_through_misses)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(PaperVolumeAbsence, near, far)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(ReidentifyConfig, enabled, description, within)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(HierarchyConfig, support_height_tolerance, support_labels)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(InputLimits, max_detections, max_text_bytes, max_object_size,
                                   max_surface_size)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(ModelsConfig, embedding_url, embedding_model,
                                   embedding_api_key_env, vision_url, vision_model,
                                   vision_api_key_env)
}  // namespace lost3dsg
namespace lost3dsg::perception {  // where argument-dependent lookup finds them
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(Settings, erode_pixels, voxel_size, outlier_neighbours,
                                   outlier_deviations, cluster_gap, support_layer, min_points,
                                   colour_clusters)
}  // namespace lost3dsg::perception
namespace lost3dsg {

void to_json(json& j, const AssociationConfig& association) {
  variant_to_json(j, association, kAssociations);
}
void from_json(const json& j, AssociationConfig& association) {
  variant_from_json(j, association, kAssociations, "/association/kind");
}
void to_json(json& j, const AbsenceConfig& absence) { variant_to_json(j, absence, kAbsences); }
void from_json(const json& j, AbsenceConfig& absence) {
  variant_from_json(j, absence, kAbsences, "/absence/kind");
}

NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(UpdateConfig, profile, lsf, match, association, box, attributes,
                                   confirmation, view, absence, reidentify, hierarchy, input,
                                   perception, models)

// ---------------------------------------------------------------------------------------------
// Overrides.

namespace {

// One option an override sets: where in to_json() (a JSON pointer), its value, and the key as
// the override spelt it, for messages ("tau_near", "match.tau_near").
struct Setting {
  json::json_pointer at;
  json value;
  std::string key;
};

// A group with alternatives: its key, its alternatives' names and JSON (with a profile's values).
struct VariantGroup {
  std::string_view key;
  std::span<const std::string_view> kinds;
  json (*alternative)(std::size_t index, std::string_view profile);
};
const VariantGroup kVariantGroups[] = {
    {"association", kAssociations,
     [](std::size_t index, std::string_view profile) {
       return json(alternative<AssociationConfig>(index, profile));
     }},
    {"absence", kAbsences,
     [](std::size_t index, std::string_view profile) {
       return json(alternative<AbsenceConfig>(index, profile));
     }},
};

// The settings of the object `value` at `at` of `schema` (the base's to_json()): a member that
// is an object where the schema has a group is read member by member; at the top, a flat key
// names its option.
void collect(const json& value, const json::json_pointer& at, const std::string& key,
             const json& schema, std::vector<Setting>& settings) {
  for (const auto& [name, member] : value.items()) {
    const json::json_pointer below = at / name;
    const std::string spelt = key.empty() ? name : key + "." + name;
    const bool group = member.is_object() && schema.contains(below) && schema.at(below).is_object();
    const UpdateConfig::FlatAlias* alias = at.empty() && !group ? alias_with_key(name) : nullptr;
    if (alias) {
      settings.push_back({json::json_pointer(std::string(alias->pointer)), member, name});
    } else if (group) {
      collect(member, below, spelt, schema, settings);
    } else {
      settings.push_back({below, member, spelt});
    }
  }
}

std::vector<Setting> settings_of(const json& overrides, const json& schema) {
  if (!overrides.is_object()) throw std::invalid_argument("config must be a JSON object");
  std::vector<Setting> settings;
  collect(overrides, json::json_pointer(), "", schema, settings);
  for (std::size_t i = 0; i < settings.size(); ++i) {
    for (std::size_t j = i + 1; j < settings.size(); ++j) {
      if (settings[i].at != settings[j].at) continue;
      throw std::invalid_argument("config keys \"" + settings[i].key + "\" and \"" +
                                  settings[j].key + "\" set the same option");
    }
  }
  return settings;
}

void check_type(const json& current, const Setting& setting) {
  if (current.type() == setting.value.type() || (current.is_number() && setting.value.is_number()))
    return;
  throw std::invalid_argument("config key \"" + setting.key + "\" must be " +
                              std::string(current.type_name()) + ", not " +
                              setting.value.type_name());
}

// Chooses the alternatives the settings name by "kind", with the values `profile` gives them.
void choose_kinds(json& merged, const std::vector<Setting>& settings, std::string_view profile) {
  for (const VariantGroup& group : kVariantGroups) {
    const json::json_pointer at = json::json_pointer("/" + std::string(group.key)) / "kind";
    for (const Setting& setting : settings) {
      if (setting.at != at) continue;
      check_type(merged.at(at), setting);
      const std::size_t index = index_of(group.kinds, setting.value, "\"" + setting.key + "\"");
      if (merged.at(at).get<std::string>() != group.kinds[index]) {
        merged[std::string(group.key)] = group.alternative(index, profile);
      }
    }
  }
}

// Why `setting` names no option of `merged`: an option of an alternative not chosen, or none.
std::string not_an_option(const json& merged, const Setting& setting, std::string_view profile) {
  for (const VariantGroup& group : kVariantGroups) {
    if (setting.at.parent_pointer() != json::json_pointer("/" + std::string(group.key))) continue;
    for (std::size_t i = 0; i < group.kinds.size(); ++i) {
      if (!group.alternative(i, profile).contains(setting.at.back())) continue;
      return "config key \"" + setting.key + "\" is an option of " + std::string(group.key) +
             " \"" + std::string(group.kinds[i]) + "\", but this config's " +
             std::string(group.key) + " is " + merged.at(std::string(group.key)).at("kind").dump() +
             " (profile \"" + std::string(profile) + "\")";
    }
  }
  return "unknown config key \"" + setting.key + "\"";
}

// The names an option's value is one of, if it is named (an enum).
std::span<const std::string_view> names_at(const json::json_pointer& at) {
  if (at == json::json_pointer("/lsf/semantics")) return kSemantics;
  if (at == json::json_pointer("/lsf/colour_metric")) return kColourMetrics;
  return {};
}

void apply(json& merged, const Setting& setting, std::string_view profile) {
  if (!merged.contains(setting.at)) {
    throw std::invalid_argument(not_an_option(merged, setting, profile));
  }
  json& current = merged[setting.at];
  check_type(current, setting);
  const std::span<const std::string_view> names = names_at(setting.at);
  if (!names.empty()) index_of(names, setting.value, "\"" + setting.key + "\"");
  current = setting.value;
}

// Throws std::invalid_argument naming the option at `pointer` unless `ok`.
template <typename Value>
void require(bool ok, std::string_view pointer, const std::string& requirement, Value value) {
  if (ok) return;
  throw std::invalid_argument("config key " + key_name(pointer) + " must be " + requirement +
                              ", not " + std::to_string(value));
}

void validate_vision(const ModelsConfig& models) {
  const std::string& url = models.vision_url;
  if (!url.empty() && !url.starts_with("http://") && !url.starts_with("https://")) {
    throw std::invalid_argument("config key " + key_name("/models/vision_url") + " is \"" +
                                url_without_secrets(url) +
                                "\"; expected an http:// or https:// URL, or \"\" for none");
  }
  if (!url.empty()) {
    refuse_secrets_in_url(url, models.vision_api_key_env, "vision model", "vision_api_key_env");
  }
  if (url.empty() != models.vision_model.empty()) {
    throw std::invalid_argument(
        "config key " + key_name("/models/vision_model") +
        (url.empty() ? " is set without \"vision_url\"" : " is required with \"vision_url\""));
  }
}

void validate_models(const ModelsConfig& models) {
  validate_vision(models);
  const std::string& url = models.embedding_url;
  if (!url.empty() && !url.starts_with("http://") && !url.starts_with("https://")) {
    throw std::invalid_argument("config key " + key_name("/models/embedding_url") + " is \"" +
                                url_without_secrets(url) +
                                "\"; expected an http:// or https:// URL, or \"\" for the "
                                "offline model");
  }
  if (!url.empty()) refuse_secrets_in_url(url, models.embedding_api_key_env);
  if (url.empty() != models.embedding_model.empty()) {
    const std::string model = key_name("/models/embedding_model");
    throw std::invalid_argument(url.empty() ? "config key " + model +
                                                  " is set without \"embedding_url\" (the "
                                                  "offline model takes no name)"
                                            : "config key " + model +
                                                  " must name the server's model when "
                                                  "\"embedding_url\" is set");
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------

UpdateConfig UpdateConfig::builtin(const std::string& profile) {
  UpdateConfig config;
  if (profile == "default") return config;
  if (profile == "paper") {
    config.profile = "paper";
    config.lsf.semantics = LsfSemantics::kPaper;
    config.association = of_profile<PaperAssociation>(profile);
    config.attributes.aggregate = false;
    config.box.window = 1;
    config.box.tolerance = 0;
    config.absence = of_profile<PaperVolumeAbsence>(profile);
    config.view.occlusion = false;
    config.reidentify.enabled = false;
    config.confirmation.below_confidence = 0;
    return config;
  }
  throw std::invalid_argument("unknown profile \"" + profile + "\" (known: default, paper)");
}

UpdateConfig UpdateConfig::with_overrides(const UpdateConfig& base, const json& overrides) {
  json merged = base.to_json();
  const std::vector<Setting> settings = settings_of(overrides, merged);
  choose_kinds(merged, settings, base.profile);
  for (const Setting& setting : settings) apply(merged, setting, base.profile);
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
  json overrides;
  try {
    overrides = json::parse(in);
  } catch (const json::parse_error& error) {
    throw std::runtime_error(config_file.string() + ": not valid JSON: " + error.what());
  }
  try {
    return with_overrides(config, overrides);
  } catch (const std::exception& error) {
    throw std::runtime_error(config_file.string() + ": " + error.what());
  }
}

json UpdateConfig::to_json() const { return *this; }

void UpdateConfig::validate() const {
  validate_models(models);
  require(confirmation.within >= 1, "/confirmation/within", "at least 1 revision",
          confirmation.within);
  require(box.window >= 1, "/box/window", "at least 1", box.window);
  require(box.tolerance >= 0, "/box/tolerance", "at least 0 metres", box.tolerance);
  require(view.min_visible_fraction > 0 && view.min_visible_fraction <= 1,
          "/view/min_visible_fraction", "in (0, 1]", view.min_visible_fraction);
  require(view.depth_noise > 0, "/view/depth_noise", "above 0", view.depth_noise);
  require(view.seen_through_evidence >= 0, "/view/seen_through_evidence", "at least 0",
          view.seen_through_evidence);
  require(reidentify.within >= 0, "/reidentify/within", "at least 0", reidentify.within);
  require(input.max_detections >= 1, "/input/max_detections", "at least 1", input.max_detections);
  require(input.max_text_bytes >= 1, "/input/max_text_bytes", "at least 1", input.max_text_bytes);
  require(input.max_object_size > 0, "/input/max_object_size", "above 0 metres",
          input.max_object_size);
  require(input.max_surface_size > 0, "/input/max_surface_size", "above 0 metres",
          input.max_surface_size);
  require(perception.erode_pixels >= 0 && perception.erode_pixels <= 50, "/perception/erode_pixels",
          "in 0..50", perception.erode_pixels);
  require(perception.voxel_size >= 0.001 && perception.voxel_size <= 1, "/perception/voxel_size",
          "in [0.001, 1] metres", perception.voxel_size);
  require(perception.outlier_neighbours >= 1 && perception.outlier_neighbours <= 100,
          "/perception/outlier_neighbours", "in 1..100", perception.outlier_neighbours);
  require(perception.outlier_deviations > 0, "/perception/outlier_deviations", "above 0",
          perception.outlier_deviations);
  require(perception.cluster_gap > 0 && perception.cluster_gap <= 10, "/perception/cluster_gap",
          "in (0, 10] metres", perception.cluster_gap);
  require(perception.support_layer >= 0 && perception.support_layer <= 1,
          "/perception/support_layer", "in [0, 1] metres", perception.support_layer);
  require(perception.min_points >= 1, "/perception/min_points", "at least 1",
          perception.min_points);
  require(perception.colour_clusters >= 1 && perception.colour_clusters <= 16,
          "/perception/colour_clusters", "in 1..16", perception.colour_clusters);
  if (const auto* frustum = std::get_if<FrustumAbsence>(&absence)) {
    require(frustum->remove_after_misses >= 1, "/absence/remove_after_misses", "at least 1",
            frustum->remove_after_misses);
    require(frustum->uncertain_remove_after_misses >= 1, "/absence/uncertain_remove_after_misses",
            "at least 1", frustum->uncertain_remove_after_misses);
    require(frustum->seen_through_misses >= 1, "/absence/seen_through_misses", "at least 1",
            frustum->seen_through_misses);
  }
}

std::span<const UpdateConfig::FlatAlias> UpdateConfig::flat_aliases() { return kFlatAliases; }

std::string_view to_string(LsfSemantics semantics) {
  return kSemantics[static_cast<std::size_t>(semantics)];
}
std::string_view to_string(ColourMetric metric) {
  return kColourMetrics[static_cast<std::size_t>(metric)];
}
std::string_view kind_of(const AssociationConfig& association) {
  return kAssociations[association.index()];
}
std::string_view kind_of(const AbsenceConfig& absence) { return kAbsences[absence.index()]; }

LsfOptions lsf_options(const LsfConfig& lsf) {
  LsfOptions options =
      lsf.semantics == LsfSemantics::kPaper ? LsfOptions::paper() : LsfOptions::ours();
  options.weights = lsf.weights;
  options.colour_metric = lsf.colour_metric;
  return options;
}

VisibilityRule visibility_rule(const ViewConfig& view) {
  return {view.occlusion_margin, view.min_visible_fraction, view.depth_noise,
          view.seen_through_evidence};
}

}  // namespace lost3dsg
