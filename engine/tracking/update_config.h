// engine/tracking/update_config.h: every threshold of the scene update in one struct, with the built-in
// profiles ("default": ours; "paper": the method as published, docs/scene-update.md) and JSON
// overrides (--config FILE). docs/scene-update.md explains each option and its default.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/embedding/http_encoder.h"
#include "engine/similarity/lsf.h"
#include "engine/tracking/visibility.h"

namespace lost3dsg {

struct UpdateConfig {
  std::string profile = "default";  //!< the built-in profile these values started from

  // --- Lost Similarity Function
  double weight_label = 0.15;  //!< a, b, c, d of LSF (the paper's values)
  double weight_colour = 0.30;
  double weight_material = 0.15;
  double weight_description = 0.40;
  //! "ours": missing or out-of-vocabulary attributes drop out, WordNet knowledge, clamped
  //! cosines; "paper": compared as text, OOV scores 0, raw cosines.
  std::string lsf_semantics = "ours";
  std::string colour_metric = "rgb";  //!< "rgb" (the paper) or "cielab" (CIEDE2000)

  // --- Sentence model for descriptions (docs/embeddings.md)
  //! "": the offline all-MiniLM-L6-v2; else the root of an OpenAI-compatible /v1/embeddings
  //! server (http:// or https://), e.g. "http://127.0.0.1:8080".
  std::string embedding_url;
  std::string embedding_model;  //!< the server's model name; required with embedding_url
  //! NAME of the environment variable holding the server's API key (never the key itself).
  std::string embedding_api_key_env = HttpEncoderConfig{}.api_key_env;

  // --- Association
  //! "assignment" (ours: one-to-one per frame, spatially gated, moves keep the id) or
  //! "paper" (greedy best match over persistent objects, delete + spawn on a move).
  std::string association = "assignment";
  double tau = 0.75;                  //!< paper: a match needs LSF > tau
  double paper_exploration_iou = 0.18;  //!< paper: exploration updates the first match with this IoU
  double paper_tracking_iou = 0.30;   //!< paper: a valid association keeps this IoU with the old box
  double paper_uncertain_distance = 0.8;  //!< paper: the old node becomes uncertain past this move
  double tau_near = 0.55;             //!< ours: LSF for a match at the node's place
  double tau_move = 0.80;             //!< ours: LSF for a match far from the node's place (a move)
  //! ours: a match at the node's place needs label or description similarity at least this
  //! (where both are known): a detection unlike the node in both is another object.
  double near_min_agreement = 0.5;
  double tau_recover = 0.70;          //!< ours: LSF for an uncertain or removed node to come back
  double tau_move_description = 0.70;  //!< ours: ... and description similarity for a move
  //! ours: far candidates (moves) need at least this label similarity: what an object is does
  //! not change when it moves, and the label index keeps the search off every other node.
  double move_min_label_similarity = 0.15;
  bool moves_in_exploration = false;  //!< ours: far matches count in exploration mode too
  double move_ambiguity_margin = 0.05;  //!< ours: a move needs this lead over the second candidate
  //! ours: a detection matched at a node's place below tau_move, whose label disagrees (below
  //! near_min_agreement), goes to a node elsewhere (a move or a recovery) that is
  //! move_ambiguity_margin more like it: an object put where another one was, before that one
  //! is seen gone.
  bool weak_near_yields = true;
  double near_gate = 0.3;             //!< ours: "at the node's place": centres within this, metres
  double near_gate_per_size = 0.3;    //!< ... plus this times the larger box diagonal
  double spatial_weight = 0.25;       //!< ours: assignment utility = LSF + this x closeness
  double spawn_min_confidence = 0.3;  //!< ours: less confident unmatched detections spawn nothing
  //! ours: an unmatched detection less confident than this becomes a node only when a second
  //! detection at its place confirms it within confirm_within revisions (0: never wait).
  double confirm_below_confidence = 0.75;
  std::int64_t confirm_within = 50;
  bool aggregate_attributes = true;   //!< ours: majority colour/material, mean embedding
  //! ours: when a detection and a persistent node have nothing but labels to compare, the
  //! detection matches on the place alone (whatever the labels' similarity, as one with no
  //! attributes at all does) if their boxes' IoU is at least this. 0: off.
  double label_only_place_iou = 0.25;
  //! ours: a node's box estimate is the running mean of its detections' boxes at its place, the
  //! n-th weighted max(1/n, 1/box_window) (about the last box_window detections); a move, or a
  //! detection centred beyond half a box diagonal from the mean, starts it again. 1: the latest
  //! detection's box.
  int box_window = 8;
  //! ours: the node's box follows that mean once a face of the mean is farther than this from
  //! the box (metres); nearer, the node keeps its box and a sighting writes no version.
  double box_tolerance = 0.01;

  // --- Evidence of absence (tracking mode, frames with a camera)
  //! "frustum" (ours: the camera's frustum and range, with occlusion from depth) or
  //! "paper_volume" (the world box around what the camera sees up to paper_volume_far).
  std::string visibility = "frustum";
  double paper_volume_near = 0.1;
  double paper_volume_far = 1.8;
  bool occlusion = true;              //!< ours: a box behind a nearer surface is not evidence
  double occlusion_margin = 0.15;     //!< metres in front of the box that still count as "it"
  //! ours: a box is in view when at least this fraction of its sample points is inside the
  //! frustum and, with depth, measured and not hidden; detectors miss what is mostly out of the
  //! image or hidden.
  double min_visible_fraction = 0.3;
  //! ours: sd of a depth cell, relative to the depth it measured (the depth sensor's noise).
  double depth_noise = 0.01;
  //! ours: depth tells that a box in view is empty (seen through: seen_through_misses) when the
  //! log-likelihood ratio of "empty" over "there", summed over the cells through it, reaches this
  //! (4.6: odds of 100 to 1).
  double seen_through_evidence = 4.6;
  int remove_after_misses = 3;        //!< ours: frames in view and not detected before removal
  int uncertain_remove_after_misses = 2;  //!< ours: the same for uncertain nodes
  //! ours: misses a frame counts when its depth passes through the node's place (kSeenThrough:
  //! the space is empty, not only the detection missing); 1: as any miss.
  int seen_through_misses = 3;
  bool recover_removed = true;        //!< ours: a removed node seen again at its place comes back
  //! ours: one object seen at two places, never together, is one node when the evidence allows
  //! it. A node first described in tracking takes the id of the one removed node described alike
  //! (an object moved unobserved, first seen again by a failed VLM call); a node removed when its
  //! place was seen empty takes the place of the one node first seen since and described alike
  //! (its object seen elsewhere by a detection too noisy to claim a move).
  bool reidentify = true;
  double reidentify_description = 0.75;  //!< ours: ... with at least this description similarity
  //! ours: ... and a node in its first this many frames takes the id of the one removed node
  //! last seen at most this many frames before it and described alike (an object moved in sight:
  //! its old place seen empty before its new one, where a noisy detection spawned a node).
  std::int64_t reidentify_within = 5;

  // --- Hierarchy
  //! An object rests on a surface when its bottom is within this height of the surface's top
  //! and their footprints overlap.
  double support_height_tolerance = 0.1;  //!< metres
  //! Labels that make a detection without a layer a supporting surface.
  std::vector<std::string> support_labels = {"table", "desk", "shelf", "counter", "countertop",
                                             "cabinet", "dresser", "nightstand", "bench",
                                             "sideboard", "workbench", "coffee table"};

  //! A built-in profile by name; throws std::invalid_argument listing the known names.
  static UpdateConfig builtin(const std::string& profile);
  //! `base` with the fields present in `overrides` replaced; an unknown key or a value of the
  //! wrong type is an error naming the key (a typo must not silently keep a default).
  static UpdateConfig with_overrides(UpdateConfig base, const nlohmann::json& overrides);
  //! builtin(profile), then the overrides of a JSON file if `config_file` is not empty.
  static UpdateConfig load(const std::string& profile, const std::filesystem::path& config_file);

  nlohmann::json to_json() const;
  //! Throws std::invalid_argument naming the key of a value out of its domain.
  void validate() const;
};

//! The LSF options of `config`: its semantics (lsf_semantics), weights and colour metric.
LsfOptions lsf_options(const UpdateConfig& config);

//! The config's thresholds for visibility_of.
VisibilityRule visibility_rule(const UpdateConfig& config);

}  // namespace lost3dsg
