// engine/tracking/update_config.h: every option of the scene update, in groups, with the built-in
// profiles ("default": ours; "paper": the method as published) and JSON overrides (--config FILE).
// Each option's default is stated once, in its group below. Two groups are alternatives, each a
// std::variant chosen once per config: the association (ours or the paper's) and the evidence of
// absence (the camera's frustum or the paper's volume); the options that both alternatives' code
// reads (confirmation, re-identification, the frustum's view of pending detections) sit in groups
// of their own. docs/scene-update.md explains every option, its JSON key and its flat alias.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/base/frame.h"
#include "engine/perception/perception.h"
#include "engine/similarity/lsf.h"
#include "engine/tracking/similarity_models.h"
#include "engine/tracking/visibility.h"

namespace lost3dsg {

//! How the LSF treats missing and out-of-vocabulary attributes (JSON: "ours", "paper").
enum class LsfSemantics {
  kOurs,   //!< they drop out and the weights renormalise; WordNet knowledge; clamped cosines
  kPaper,  //!< compared as text ("unknown" equals "unknown"); out of vocabulary 0; raw cosines
};

//! "lsf": the Lost Similarity Function that compares a detection with a node.
struct LsfConfig {
  LsfWeights weights;  //!< a, b, c, d: each component's share of the total (the paper's values)
  LsfSemantics semantics = LsfSemantics::kOurs;  //!< what a missing or unknown attribute scores
  //! "rgb" (the paper: RGB distance) or "cielab" (CIEDE2000): how far apart two colours score.
  ColourMetric colour_metric = ColourMetric::rgb_euclidean;
};

//! "match": when a detection, or a node, is like a node and at its place. Our association, the
//! confirmation of doubtful detections and re-identification read these, so they apply whichever
//! association is chosen.
struct MatchConfig {
  //! "At the node's place": centres within this (metres), plus near_gate_per_size; wider: fewer
  //! spawns, and a near look-alike taken for the node.
  double near_gate = 0.3;
  double near_gate_per_size = 0.3;  //!< ... times the larger box diagonal: big boxes gate wider
  //! LSF a match at the node's place needs (a confirmation too): lower, more sightings merged.
  double tau_near = 0.55;
  //! LSF an uncertain or removed node needs to come back (a re-identification too).
  double tau_recover = 0.70;
  //! Description similarity a move, a link to one or a re-identification needs (where both sides
  //! are described): what tells look-alikes apart must agree before a node leaves its place.
  double tau_move_description = 0.80;
  //! Label similarity far candidates (moves, re-identifications) need: what an object is does
  //! not change when it moves, and the label index keeps the search off every other node.
  double move_min_label_similarity = 0.15;
  //! Lead over the second candidate a move or a re-identification needs; with less, a look-alike
  //! makes a move doubtful (a new node, the old one uncertain) and re-identifies nothing.
  double move_ambiguity_margin = 0.05;
};

//! Our association ("assignment"): one-to-one per frame by maximal utility, spatially gated; a
//! far match is a move and keeps the id.
struct OursAssociation {
  //! LSF a match far from the node's place (a move) needs: lower, more moves and fewer spawns.
  double tau_move = 0.80;
  //! A match at the node's place needs label or description similarity at least this (where both
  //! are known): a detection unlike the node in both is another object, not a sighting.
  double near_min_agreement = 0.5;
  //! Far matches (moves) count in exploration mode too; false: mapping assumes a static world.
  bool moves_in_exploration = false;
  //! A match at a node's place below tau_move whose label disagrees (below near_min_agreement)
  //! goes to a node elsewhere that is move_ambiguity_margin more like it: an object put where
  //! another one was, before that one is seen gone.
  bool weak_near_yields = true;
  //! Assignment utility = LSF + this x closeness (1 at the centre, 0 at the gate): the nearer of
  //! two nodes alike wins.
  double spatial_weight = 0.25;
  //! An unmatched detection less confident than this is dropped: it spawns no node.
  double spawn_min_confidence = 0.3;
  //! With only labels to compare, a detection on a persistent node's box (IoU at least this)
  //! matches it on the place alone, whatever the labels' similarity (a failed VLM call). 0: off.
  double label_only_place_iou = 0.25;
  //! A removed node may match far from its place and come back (it moved while unobserved);
  //! false: only at its place.
  bool recover_removed = true;
};

//! The paper's association ("paper"): the best match over persistent nodes, many detections to a
//! node; a tracking match away from the node's box deletes it and spawns a new one.
struct PaperAssociation {
  double tau = 0.75;  //!< a match needs LSF above this (strictly): lower, more matches
  //! Exploration updates the first match whose box overlaps the detection's by this IoU.
  double exploration_iou = 0.18;
  //! A tracking match whose IoU with the node's box is below this replaces the node by a new one.
  double tracking_iou = 0.30;
  //! ... and the replaced node becomes uncertain, not removed, past this move (metres).
  double uncertain_distance = 0.8;
};

//! "association": which association runs; its options are those of the alternative chosen.
using AssociationConfig = std::variant<OursAssociation, PaperAssociation>;

//! "box": a node's box, estimated from its detections' boxes at its place.
struct BoxConfig {
  //! The box estimate is the running mean of about the last this many detections at the node's
  //! place (the n-th weighted max(1/n, 1/window)); a move, or a detection centred beyond half a box
  //! diagonal from the mean, starts it again. 1: the latest detection's box.
  int window = 8;
  //! The node's box follows that mean once a face of it is farther than this (metres); nearer,
  //! the node keeps its box and a sighting writes no version.
  double tolerance = 0.01;
};

//! "attributes": a node's label, colour, material and description, from its detections'.
struct AttributesConfig {
  //! Majority label, colour and material, mean description embedding and the description text
  //! nearest that mean; false: the latest detection's of each.
  bool aggregate = true;
};

//! "confirmation": doubtful detections that matched nothing wait for a second sighting.
struct ConfirmationConfig {
  //! An unmatched detection less confident than this becomes a node only when a second detection
  //! at its place confirms it (a false detection is rarely repeated there). 0: never wait.
  double below_confidence = 0.75;
  //! Revisions a pending detection waits; it lapses sooner when its place is in view without it.
  std::int64_t within = 50;
};

//! "view": when the camera should have seen a box (frames with a camera): the evidence of the
//! frustum absence, and what makes a pending detection lapse (with either absence).
struct ViewConfig {
  //! With depth, a box behind a nearer surface is hidden: no evidence; false: depth is ignored.
  bool occlusion = true;
  //! Metres in front of a box that a measured surface still counts as the box, not a cover.
  double occlusion_margin = 0.15;
  //! A box is in view when at least this fraction of its sample points is inside the frustum and,
  //! with depth, measured and not hidden: detectors miss what is mostly out of the image or hidden.
  double min_visible_fraction = 0.3;
  //! Sd of a depth cell relative to the depth it measured (the sensor's noise; the sim's is 0.01).
  double depth_noise = 0.01;
  //! Depth tells that a box in view is empty (kSeenThrough) when the log-likelihood ratio of
  //! "empty" over "there", summed over the cells through it, reaches this (4.6: odds of 100 to 1).
  double seen_through_evidence = 4.6;
};

//! Our evidence of absence ("frustum"): misses in the camera's frustum and range (ViewConfig)
//! are counted; a node goes after a few.
struct FrustumAbsence {
  int remove_after_misses = 3;  //!< frames in view and not detected before a node is removed
  int uncertain_remove_after_misses = 2;  //!< the same for an uncertain node
  //! Misses a frame counts when its depth passes through the node's place (the space is empty,
  //! not only the detection missing). 1: as any miss.
  int seen_through_misses = 3;
};

//! The paper's evidence of absence ("paper_volume"): every unseen node whose centre is inside the
//! world box around what the camera sees, between near and far, is removed at once.
struct PaperVolumeAbsence {
  double near = 0.1;  //!< the visible volume starts this far from the camera (metres)
  double far = 1.8;   //!< ... and ends this far: farther, more nodes removed per frame
};

//! "absence": what tells that a node is gone; its options are those of the alternative chosen.
using AbsenceConfig = std::variant<FrustumAbsence, PaperVolumeAbsence>;

//! "reidentify": one object seen at two places, never together, is one node when the evidence
//! allows it (with match's tau_recover, tau_move_description, move_min_label_similarity and
//! move_ambiguity_margin). A node first described in tracking takes the id of the one removed node
//! described alike (an object moved unobserved, first seen again by a failed VLM call); a node
//! removed when its place was seen empty takes the place of the one node first seen since and
//! described alike (its object seen elsewhere by a detection too noisy to claim a move).
struct ReidentifyConfig {
  bool enabled = true;        //!< false: every node seen anew stays a new node
  double description = 0.80;  //!< description similarity a re-identification needs
  //! A node in its first this many revisions takes the id of the one removed node last seen at
  //! most this many revisions before it and described alike (an object moved in sight: its old
  //! place seen empty before its new one, where a noisy detection spawned a node). Revisions, not
  //! seqs: they order the frames of all sources; with k sources interleaving, each source's share
  //! of the window is about within / k frames.
  std::int64_t within = 5;
};

//! "hierarchy": rooms -> supporting surfaces -> objects.
struct HierarchyConfig {
  //! An object rests on a surface when its bottom is within this height (metres) of the surface's
  //! top and their footprints overlap; else it belongs to its room.
  double support_height_tolerance = 0.1;
  //! Labels that make a detection without a layer a supporting surface (else an object).
  std::vector<std::string> support_labels = {
      "table",   "desk",       "shelf", "counter",   "countertop", "cabinet",
      "dresser", "nightstand", "bench", "sideboard", "workbench",  "coffee table"};
};

//! "input": InputLimits (engine/base/frame.h), the bounds the parser applies to every line.
using InputConfig = InputLimits;
//! "perception": how the parser makes a detection's box from its mask (engine/perception).
using PerceptionConfig = perception::Settings;

//! The scene update's options. JSON (to_json, --config): {"profile": ..., "lsf": {...}, "match":
//! {...}, "association": {"kind": "assignment", ...}, ...}, a key per group as named above.
struct UpdateConfig {
  std::string profile = "default";  //!< the built-in profile these values started from
  LsfConfig lsf;
  MatchConfig match;
  AssociationConfig association;  //!< OursAssociation unless chosen otherwise
  BoxConfig box;
  AttributesConfig attributes;
  ConfirmationConfig confirmation;
  ViewConfig view;
  AbsenceConfig absence;  //!< FrustumAbsence unless chosen otherwise
  ReidentifyConfig reidentify;
  HierarchyConfig hierarchy;
  InputConfig input;
  PerceptionConfig perception;
  ModelsConfig models;  //!< the sentence model (SimilarityModels::from_config)

  //! A built-in profile by name; throws std::invalid_argument listing the known names.
  static UpdateConfig builtin(const std::string& profile);
  //! `base` with the options present in `overrides` replaced: nested groups as to_json() writes
  //! them (a group may be partial), or the flat keys of flat_aliases(), or both (one option set
  //! twice is an error). "kind" in "association" or "absence" (flat: "association",
  //! "visibility") chooses that alternative, with the values base's profile gives it. An unknown
  //! key, an option of the alternative not chosen, or a value of the wrong type or out of its
  //! domain is an error naming the key (a typo must not silently keep a default).
  static UpdateConfig with_overrides(const UpdateConfig& base, const nlohmann::json& overrides);
  //! builtin(profile), then the overrides of a JSON file if `config_file` is not empty.
  static UpdateConfig load(const std::string& profile, const std::filesystem::path& config_file);

  //! Every option, nested by group; with_overrides(builtin(profile), to_json()) gives it back.
  nlohmann::json to_json() const;
  //! Throws std::invalid_argument naming the key of a value out of its domain.
  void validate() const;

  //! A key of the first, flat config format and the option it names: a JSON pointer into to_json().
  struct FlatAlias {
    std::string_view key;
    std::string_view pointer;
  };
  //! Every flat key, each naming one option; with_overrides accepts them all.
  static std::span<const FlatAlias> flat_aliases();
};

//! The config's names of the values ("ours", "paper"; "rgb", "cielab").
std::string_view to_string(LsfSemantics semantics);
std::string_view to_string(ColourMetric metric);
//! The config's name of the alternative chosen ("assignment", "paper"; "frustum", "paper_volume").
std::string_view kind_of(const AssociationConfig& association);
std::string_view kind_of(const AbsenceConfig& absence);

//! The LSF options of `lsf`: its semantics, weights and colour metric.
LsfOptions lsf_options(const LsfConfig& lsf);

//! The thresholds of `view` for visibility_of.
VisibilityRule visibility_rule(const ViewConfig& view);

}  // namespace lost3dsg
