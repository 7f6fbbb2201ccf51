// The scene update's configuration: nested groups, the flat keys of the first format as aliases,
// the alternatives of the association and of the evidence of absence, and the built-in profiles.
#include "engine/tracking/update_config.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <functional>
#include <set>
#include <stdexcept>
#include <string>

#include "engine/embedding/http_encoder.h"

namespace lost3dsg {
namespace {

using nlohmann::json;
using testing::AllOf;
using testing::HasSubstr;

// The message of the std::invalid_argument that with_overrides throws for `overrides`.
std::string error_of(const std::string& profile, const json& overrides) {
  try {
    UpdateConfig::with_overrides(UpdateConfig::builtin(profile), overrides);
  } catch (const std::invalid_argument& error) {
    return error.what();
  }
  ADD_FAILURE() << "accepted: " << overrides.dump();
  return "";
}

const OursAssociation& ours(const UpdateConfig& config) {
  return std::get<OursAssociation>(config.association);
}
const PaperAssociation& paper(const UpdateConfig& config) {
  return std::get<PaperAssociation>(config.association);
}
const FrustumAbsence& frustum(const UpdateConfig& config) {
  return std::get<FrustumAbsence>(config.absence);
}
const PaperVolumeAbsence& volume(const UpdateConfig& config) {
  return std::get<PaperVolumeAbsence>(config.absence);
}

TEST(UpdateConfig, NestedJsonIsParsedIntoTheGroups) {
  const UpdateConfig config = UpdateConfig::with_overrides(
      UpdateConfig::builtin("default"),
      {
          {"lsf",
           {{"weights", {{"label", 0.2}}}, {"semantics", "paper"}, {"colour_metric", "cielab"}}},
          {"match", {{"tau_near", 0.6}, {"near_gate", 0.4}}},
          {"association",
           {{"kind", "assignment"}, {"tau_move", 0.85}, {"weak_near_yields", false}}},
          {"box", {{"window", 4}, {"tolerance", 0.02}}},
          {"attributes", {{"aggregate", false}}},
          {"confirmation", {{"below_confidence", 0.5}, {"within", 20}}},
          {"view", {{"occlusion", false}, {"depth_noise", 0.02}}},
          {"absence", {{"kind", "frustum"}, {"remove_after_misses", 4}}},
          {"reidentify", {{"enabled", false}, {"within", 7}}},
          {"hierarchy", {{"support_labels", {"table"}}}},
          {"models", {{"embedding_api_key_env", "MY_KEY"}}},
      });
  EXPECT_EQ(config.lsf.weights.label, 0.2);
  EXPECT_EQ(config.lsf.weights.colour, LsfWeights{}.colour) << "a partial group keeps the rest";
  EXPECT_EQ(config.lsf.semantics, LsfSemantics::kPaper);
  EXPECT_EQ(config.lsf.colour_metric, ColourMetric::ciede2000);
  EXPECT_EQ(config.match.tau_near, 0.6);
  EXPECT_EQ(config.match.near_gate, 0.4);
  EXPECT_EQ(ours(config).tau_move, 0.85);
  EXPECT_FALSE(ours(config).weak_near_yields);
  EXPECT_EQ(ours(config).spatial_weight, OursAssociation{}.spatial_weight);
  EXPECT_EQ(config.box.window, 4);
  EXPECT_EQ(config.box.tolerance, 0.02);
  EXPECT_FALSE(config.attributes.aggregate);
  EXPECT_EQ(config.confirmation.below_confidence, 0.5);
  EXPECT_EQ(config.confirmation.within, 20);
  EXPECT_FALSE(config.view.occlusion);
  EXPECT_EQ(config.view.depth_noise, 0.02);
  EXPECT_EQ(frustum(config).remove_after_misses, 4);
  EXPECT_FALSE(config.reidentify.enabled);
  EXPECT_EQ(config.reidentify.within, 7);
  EXPECT_EQ(config.hierarchy.support_labels, std::vector<std::string>{"table"});
  EXPECT_EQ(config.models.embedding_api_key_env, "MY_KEY");

  const UpdateConfig chosen = UpdateConfig::with_overrides(
      UpdateConfig::builtin("default"), {{"association", {{"kind", "paper"}, {"tau", 0.7}}},
                                         {"absence", {{"kind", "paper_volume"}, {"far", 2.5}}}});
  EXPECT_EQ(paper(chosen).tau, 0.7);
  EXPECT_EQ(paper(chosen).tracking_iou, PaperAssociation{}.tracking_iou);
  EXPECT_EQ(volume(chosen).far, 2.5);
  EXPECT_EQ(volume(chosen).near, PaperVolumeAbsence{}.near);
}

// One flat key of the first format: a value for it, and whether the config has it there.
struct Flat {
  const char* key;
  json value;
  std::function<bool(const UpdateConfig&)> holds;
  const char* profile = "default";  // a profile that chooses the key's alternative
};

TEST(UpdateConfig, EveryFlatKeyIsAnAliasOfItsNestedOption) {
  const Flat flat[] = {
      {"profile", "mine", [](auto& c) { return c.profile == "mine"; }},
      {"weight_label", 0.1, [](auto& c) { return c.lsf.weights.label == 0.1; }},
      {"weight_colour", 0.2, [](auto& c) { return c.lsf.weights.colour == 0.2; }},
      {"weight_material", 0.3, [](auto& c) { return c.lsf.weights.material == 0.3; }},
      {"weight_description", 0.5, [](auto& c) { return c.lsf.weights.description == 0.5; }},
      {"lsf_semantics", "paper", [](auto& c) { return c.lsf.semantics == LsfSemantics::kPaper; }},
      {"colour_metric", "cielab",
       [](auto& c) { return c.lsf.colour_metric == ColourMetric::ciede2000; }},
      {"embedding_url", "http://h:1",
       [](auto& c) { return c.models.embedding_url == "http://h:1"; }},
      {"embedding_model", "", [](auto& c) { return c.models.embedding_model.empty(); }},
      {"embedding_api_key_env", "K", [](auto& c) { return c.models.embedding_api_key_env == "K"; }},
      {"association", "paper",
       [](auto& c) { return std::holds_alternative<PaperAssociation>(c.association); }},
      {"tau", 0.6, [](auto& c) { return paper(c).tau == 0.6; }, "paper"},
      {"paper_exploration_iou", 0.2, [](auto& c) { return paper(c).exploration_iou == 0.2; },
       "paper"},
      {"paper_tracking_iou", 0.4, [](auto& c) { return paper(c).tracking_iou == 0.4; }, "paper"},
      {"paper_uncertain_distance", 0.9, [](auto& c) { return paper(c).uncertain_distance == 0.9; },
       "paper"},
      {"tau_near", 0.5, [](auto& c) { return c.match.tau_near == 0.5; }},
      {"near_min_agreement", 0.4, [](auto& c) { return ours(c).near_min_agreement == 0.4; }},
      {"tau_move", 0.9, [](auto& c) { return ours(c).tau_move == 0.9; }},
      {"tau_recover", 0.6, [](auto& c) { return c.match.tau_recover == 0.6; }},
      {"tau_move_description", 0.6, [](auto& c) { return c.match.tau_move_description == 0.6; }},
      {"move_min_label_similarity", 0.2,
       [](auto& c) { return c.match.move_min_label_similarity == 0.2; }},
      {"moves_in_exploration", true, [](auto& c) { return ours(c).moves_in_exploration; }},
      {"move_ambiguity_margin", 0.1, [](auto& c) { return c.match.move_ambiguity_margin == 0.1; }},
      {"weak_near_yields", false, [](auto& c) { return !ours(c).weak_near_yields; }},
      {"near_gate", 0.4, [](auto& c) { return c.match.near_gate == 0.4; }},
      {"near_gate_per_size", 0.2, [](auto& c) { return c.match.near_gate_per_size == 0.2; }},
      {"spatial_weight", 0.5, [](auto& c) { return ours(c).spatial_weight == 0.5; }},
      {"spawn_min_confidence", 0.4, [](auto& c) { return ours(c).spawn_min_confidence == 0.4; }},
      {"confirm_below_confidence", 0.6,
       [](auto& c) { return c.confirmation.below_confidence == 0.6; }},
      {"confirm_within", 9, [](auto& c) { return c.confirmation.within == 9; }},
      {"aggregate_attributes", false, [](auto& c) { return !c.attributes.aggregate; }},
      {"label_only_place_iou", 0.5, [](auto& c) { return ours(c).label_only_place_iou == 0.5; }},
      {"box_window", 3, [](auto& c) { return c.box.window == 3; }},
      {"box_tolerance", 0.05, [](auto& c) { return c.box.tolerance == 0.05; }},
      {"visibility", "paper_volume",
       [](auto& c) { return std::holds_alternative<PaperVolumeAbsence>(c.absence); }},
      {"paper_volume_near", 0.2, [](auto& c) { return volume(c).near == 0.2; }, "paper"},
      {"paper_volume_far", 2.0, [](auto& c) { return volume(c).far == 2.0; }, "paper"},
      {"occlusion", false, [](auto& c) { return !c.view.occlusion; }},
      {"occlusion_margin", 0.1, [](auto& c) { return c.view.occlusion_margin == 0.1; }},
      {"min_visible_fraction", 0.5, [](auto& c) { return c.view.min_visible_fraction == 0.5; }},
      {"depth_noise", 0.02, [](auto& c) { return c.view.depth_noise == 0.02; }},
      {"seen_through_evidence", 3.0, [](auto& c) { return c.view.seen_through_evidence == 3.0; }},
      {"remove_after_misses", 4, [](auto& c) { return frustum(c).remove_after_misses == 4; }},
      {"uncertain_remove_after_misses", 1,
       [](auto& c) { return frustum(c).uncertain_remove_after_misses == 1; }},
      {"seen_through_misses", 2, [](auto& c) { return frustum(c).seen_through_misses == 2; }},
      {"recover_removed", false, [](auto& c) { return !ours(c).recover_removed; }},
      {"reidentify", false, [](auto& c) { return !c.reidentify.enabled; }},
      {"reidentify_description", 0.8, [](auto& c) { return c.reidentify.description == 0.8; }},
      {"reidentify_within", 2, [](auto& c) { return c.reidentify.within == 2; }},
      {"support_height_tolerance", 0.2,
       [](auto& c) { return c.hierarchy.support_height_tolerance == 0.2; }},
      {"support_labels", json::array({"desk"}),
       [](auto& c) { return c.hierarchy.support_labels == std::vector<std::string>{"desk"}; }},
      {"max_detections", 20, [](auto& c) { return c.input.max_detections == 20; }},
      {"max_text_bytes", 64, [](auto& c) { return c.input.max_text_bytes == 64; }},
      {"max_object_size", 3.5, [](auto& c) { return c.input.max_object_size == 3.5; }},
      {"max_surface_size", 12, [](auto& c) { return c.input.max_surface_size == 12; }},
      {"mask_erode_pixels", 3, [](auto& c) { return c.perception.erode_pixels == 3; }},
      {"mask_voxel_size", 0.01, [](auto& c) { return c.perception.voxel_size == 0.01; }},
      {"mask_outlier_neighbours", 8, [](auto& c) { return c.perception.outlier_neighbours == 8; }},
      {"mask_outlier_deviations", 1.5,
       [](auto& c) { return c.perception.outlier_deviations == 1.5; }},
      {"mask_cluster_gap", 0.05, [](auto& c) { return c.perception.cluster_gap == 0.05; }},
      {"mask_support_layer", 0.01, [](auto& c) { return c.perception.support_layer == 0.01; }},
      {"mask_min_points", 9, [](auto& c) { return c.perception.min_points == 9; }},
      {"mask_colour_clusters", 4, [](auto& c) { return c.perception.colour_clusters == 4; }},
      {"vision_url", "http://v:1", [](auto& c) { return c.models.vision_url == "http://v:1"; }},
      {"vision_model", "", [](auto& c) { return c.models.vision_model.empty(); }},
      {"vision_api_key_env", "MY_KEY",
       [](auto& c) { return c.models.vision_api_key_env == "MY_KEY"; }},
  };
  std::set<std::string> keys;
  for (const Flat& f : flat) {
    json overrides = {{f.key, f.value}};
    if (std::string(f.key) == "embedding_url") overrides["embedding_model"] = "m";
    if (std::string(f.key) == "vision_url") overrides["vision_model"] = "m";
    const UpdateConfig config =
        UpdateConfig::with_overrides(UpdateConfig::builtin(f.profile), overrides);
    EXPECT_TRUE(f.holds(config)) << f.key;
    keys.insert(f.key);
  }
  // The table is the flat format's whole list (the 51 keys of the flat struct, the 4 of "input",
  // the 8 of "perception" and the 3 of the vision model since), and every alias.
  EXPECT_EQ(keys.size(), 66u);
  std::set<std::string> aliases;
  for (const UpdateConfig::FlatAlias& alias : UpdateConfig::flat_aliases()) {
    aliases.insert(std::string(alias.key));
  }
  EXPECT_EQ(aliases, keys);
}

// The leaves of `j` (arrays are leaves), as JSON pointers.
void leaves(const json& j, const json::json_pointer& at, std::set<std::string>& out) {
  if (!j.is_object()) {
    out.insert(at.to_string());
    return;
  }
  for (const auto& [key, value] : j.items()) leaves(value, at / key, out);
}

TEST(UpdateConfig, EveryOptionHasOneFlatAlias) {
  std::set<std::string> options;
  leaves(UpdateConfig::builtin("default").to_json(), json::json_pointer(), options);
  leaves(UpdateConfig::builtin("paper").to_json(), json::json_pointer(), options);
  std::multiset<std::string> named;
  for (const UpdateConfig::FlatAlias& alias : UpdateConfig::flat_aliases()) {
    named.insert(std::string(alias.pointer));
  }
  EXPECT_EQ(std::set<std::string>(named.begin(), named.end()), options);
  EXPECT_EQ(named.size(), options.size()) << "an option with two flat keys";
}

// The flat JSON of the default profile before the options were nested (to_json() then, with the
// input bounds added since, and the description bars 0.8 since issue #19), and where the paper
// profile's differed.
const char* const kFlatDefault = R"({"aggregate_attributes": true, "association": "assignment",
    "box_tolerance": 0.01, "box_window": 8, "colour_metric": "rgb", "confirm_below_confidence": 0.75,
    "confirm_within": 50, "depth_noise": 0.01, "embedding_api_key_env": "LOST3DSG_EMBEDDING_API_KEY",
    "embedding_model": "", "embedding_url": "", "label_only_place_iou": 0.25, "lsf_semantics": "ours",
    "max_detections": 1000, "max_object_size": 10.0, "max_surface_size": 50.0,
    "max_text_bytes": 4096, "vision_url": "", "vision_model": "",
    "vision_api_key_env": "LOST3DSG_VISION_API_KEY", "mask_erode_pixels": 2, "mask_voxel_size": 0.02,
    "mask_outlier_neighbours": 16, "mask_outlier_deviations": 2.0, "mask_cluster_gap": 0.03,
    "mask_support_layer": 0.02, "mask_min_points": 5, "mask_colour_clusters": 3,
    "min_visible_fraction": 0.3, "move_ambiguity_margin": 0.05, "move_min_label_similarity": 0.15,
    "moves_in_exploration": false, "near_gate": 0.3, "near_gate_per_size": 0.3,
    "near_min_agreement": 0.5, "occlusion": true, "occlusion_margin": 0.15,
    "paper_exploration_iou": 0.18, "paper_tracking_iou": 0.3, "paper_uncertain_distance": 0.8,
    "paper_volume_far": 1.8, "paper_volume_near": 0.1, "profile": "default", "recover_removed": true,
    "reidentify": true, "reidentify_description": 0.8, "reidentify_within": 5,
    "remove_after_misses": 3, "seen_through_evidence": 4.6, "seen_through_misses": 3,
    "spatial_weight": 0.25, "spawn_min_confidence": 0.3, "support_height_tolerance": 0.1,
    "support_labels": ["table", "desk", "shelf", "counter", "countertop", "cabinet", "dresser",
    "nightstand", "bench", "sideboard", "workbench", "coffee table"], "tau": 0.75, "tau_move": 0.8,
    "tau_move_description": 0.8, "tau_near": 0.55, "tau_recover": 0.7,
    "uncertain_remove_after_misses": 2, "visibility": "frustum", "weak_near_yields": true,
    "weight_colour": 0.3, "weight_description": 0.4, "weight_label": 0.15, "weight_material": 0.15})";
const char* const kFlatPaperDifferences = R"({"aggregate_attributes": false,
    "association": "paper", "box_tolerance": 0.0, "box_window": 1, "confirm_below_confidence": 0.0,
    "label_only_place_iou": 0.0, "lsf_semantics": "paper", "occlusion": false, "profile": "paper",
    "recover_removed": false, "reidentify": false, "visibility": "paper_volume"})";

// --profile selects the values it did before: those of the alternatives it chooses, and those a
// config that chooses the others gets.
TEST(UpdateConfig, ProfilesKeepTheirValues) {
  json paper_before = json::parse(kFlatDefault);
  paper_before.update(json::parse(kFlatPaperDifferences));
  for (const json& before : {json::parse(kFlatDefault), paper_before}) {
    const std::string profile = before["profile"];
    const UpdateConfig config = UpdateConfig::builtin(profile);
    const json chosen = config.to_json();
    const json others =
        UpdateConfig::with_overrides(
            config, {{"association", profile == "paper" ? "assignment" : "paper"},
                     {"visibility", profile == "paper" ? "frustum" : "paper_volume"}})
            .to_json();
    for (const UpdateConfig::FlatAlias& alias : UpdateConfig::flat_aliases()) {
      const json::json_pointer at{std::string(alias.pointer)};
      const json& now = chosen.contains(at) ? chosen.at(at) : others.at(at);
      EXPECT_EQ(now, before.at(std::string(alias.key))) << profile << ": " << alias.key;
    }
  }
}

TEST(UpdateConfig, PaperProfileChoosesThePapersAlternatives) {
  const UpdateConfig paper_config = UpdateConfig::builtin("paper");
  EXPECT_TRUE(std::holds_alternative<PaperAssociation>(paper_config.association));
  EXPECT_TRUE(std::holds_alternative<PaperVolumeAbsence>(paper_config.absence));
  EXPECT_EQ(kind_of(paper_config.association), "paper");
  EXPECT_EQ(kind_of(paper_config.absence), "paper_volume");
  const UpdateConfig ours_config = UpdateConfig::builtin("default");
  EXPECT_TRUE(std::holds_alternative<OursAssociation>(ours_config.association));
  EXPECT_TRUE(std::holds_alternative<FrustumAbsence>(ours_config.absence));

  // A paper config that chooses our association gets the paper's values of it.
  const UpdateConfig switched =
      UpdateConfig::with_overrides(paper_config, {{"association", "assignment"}});
  EXPECT_EQ(ours(switched).label_only_place_iou, 0);
  EXPECT_FALSE(ours(switched).recover_removed);
  EXPECT_TRUE(std::holds_alternative<PaperVolumeAbsence>(switched.absence));
  // Naming the alternative already chosen keeps its values.
  const UpdateConfig same =
      UpdateConfig::with_overrides(UpdateConfig::with_overrides(ours_config, {{"tau_move", 0.9}}),
                                   {{"association", "assignment"}});
  EXPECT_EQ(ours(same).tau_move, 0.9);
}

TEST(UpdateConfig, ToJsonReadsBack) {
  for (const char* profile : {"default", "paper"}) {
    const UpdateConfig config = UpdateConfig::builtin(profile);
    EXPECT_EQ(UpdateConfig::with_overrides(config, config.to_json()).to_json(), config.to_json());
    EXPECT_EQ(
        UpdateConfig::with_overrides(UpdateConfig::builtin("default"), config.to_json()).to_json(),
        config.to_json())
        << profile;
  }
}

TEST(UpdateConfig, UnknownKeysAreRejectedNamingThem) {
  EXPECT_EQ(error_of("default", {{"tua_near", 0.6}}), "unknown config key \"tua_near\"");
  EXPECT_EQ(error_of("default", {{"match", {{"tua_near", 0.6}}}}),
            "unknown config key \"match.tua_near\"");
  EXPECT_EQ(error_of("default", {{"lsf", {{"weights", {{"labl", 1}}}}}}),
            "unknown config key \"lsf.weights.labl\"");
  EXPECT_EQ(error_of("default", {{"matching", {{"tau_near", 0.6}}}}),
            "unknown config key \"matching\"");
  EXPECT_THAT(error_of("default", json::array()), HasSubstr("must be a JSON object"));
}

TEST(UpdateConfig, KeysOfTheAlternativeNotChosenAreRejected) {
  EXPECT_EQ(error_of("default", {{"tau", 0.7}}),
            "config key \"tau\" is an option of association \"paper\", but this config's "
            "association is \"assignment\" (profile \"default\")");
  EXPECT_THAT(error_of("paper", {{"tau_move", 0.7}}),
              AllOf(HasSubstr("\"tau_move\""), HasSubstr("association \"assignment\""),
                    HasSubstr("is \"paper\""), HasSubstr("profile \"paper\"")));
  EXPECT_THAT(error_of("paper", {{"remove_after_misses", 4}}),
              AllOf(HasSubstr("\"remove_after_misses\""), HasSubstr("absence \"frustum\""),
                    HasSubstr("is \"paper_volume\""), HasSubstr("profile \"paper\"")));
  EXPECT_THAT(error_of("default", {{"absence", {{"far", 2.0}}}}),
              AllOf(HasSubstr("\"absence.far\""), HasSubstr("absence \"paper_volume\""),
                    HasSubstr("is \"frustum\"")));
  // Chosen in the same config, the alternative's keys are options.
  EXPECT_EQ(paper(UpdateConfig::with_overrides(UpdateConfig::builtin("default"),
                                               {{"association", "paper"}, {"tau", 0.7}}))
                .tau,
            0.7);
  // ... and those of the other one no longer are.
  EXPECT_THAT(error_of("default", {{"association", "paper"}, {"tau_move", 0.7}}),
              HasSubstr("is an option of association \"assignment\""));
  // Options the alternatives share stay options with either.
  EXPECT_EQ(UpdateConfig::with_overrides(UpdateConfig::builtin("paper"), {{"tau_near", 0.6}})
                .match.tau_near,
            0.6);
}

TEST(UpdateConfig, BadValuesAreNamed) {
  EXPECT_EQ(error_of("default", {{"box_window", "8"}}),
            "config key \"box_window\" must be number, not string");
  EXPECT_EQ(error_of("default", {{"association", 3}}),
            "config key \"association\" must be string, not number");
  EXPECT_EQ(error_of("default", {{"lsf", "paper"}}),
            "config key \"lsf\" must be object, not string");
  EXPECT_EQ(error_of("default", {{"lsf_semantics", "theirs"}}),
            "config key \"lsf_semantics\" is \"theirs\"; expected one of ours, paper");
  EXPECT_EQ(error_of("default", {{"lsf", {{"colour_metric", "hsv"}}}}),
            "config key \"lsf.colour_metric\" is \"hsv\"; expected one of rgb, cielab");
  EXPECT_EQ(error_of("default", {{"association", {{"kind", "greedy"}}}}),
            "config key \"association.kind\" is \"greedy\"; expected one of assignment, paper");
  EXPECT_EQ(error_of("default", {{"visibility", "cone"}}),
            "config key \"visibility\" is \"cone\"; expected one of frustum, paper_volume");
  EXPECT_EQ(error_of("default", {{"tau_near", 0.6}, {"match", {{"tau_near", 0.5}}}}),
            "config keys \"match.tau_near\" and \"tau_near\" set the same option");
  // validate(): both spellings of the key.
  EXPECT_EQ(error_of("default", {{"box_window", 0}}),
            "config key \"box.window\" (\"box_window\") must be at least 1, not 0");
  EXPECT_THAT(error_of("default", {{"absence", {{"seen_through_misses", 0}}}}),
              HasSubstr("\"absence.seen_through_misses\" (\"seen_through_misses\")"));
  EXPECT_THAT(error_of("default", {{"confirm_within", 0}}), HasSubstr("at least 1 revision"));
  EXPECT_THAT(error_of("default", {{"min_visible_fraction", 0}}), HasSubstr("in (0, 1]"));
  EXPECT_THAT(error_of("default", {{"embedding_url", "ftp://x"}, {"embedding_model", "m"}}),
              HasSubstr("\"embedding_url\""));
  EXPECT_THAT(error_of("default", {{"models", {{"embedding_url", "http://x"}}}}),
              HasSubstr("\"embedding_model\""));
}

TEST(UpdateConfig, EnumsHaveTheirConfigNames) {
  EXPECT_EQ(to_string(LsfSemantics::kOurs), "ours");
  EXPECT_EQ(to_string(LsfSemantics::kPaper), "paper");
  EXPECT_EQ(to_string(ColourMetric::rgb_euclidean), "rgb");
  EXPECT_EQ(to_string(ColourMetric::ciede2000), "cielab");
  const LsfOptions paper_options = lsf_options(UpdateConfig::builtin("paper").lsf);
  EXPECT_FALSE(paper_options.missing_drops_out);
  EXPECT_FALSE(paper_options.lexical_knowledge);
}

TEST(ModelsConfig, TheKeyVariableIsTheHttpEncodersDefault) {
  EXPECT_EQ(ModelsConfig{}.embedding_api_key_env, HttpEncoderConfig{}.api_key_env);
}

}  // namespace
}  // namespace lost3dsg
