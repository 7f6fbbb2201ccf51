// eval/metrics.h: the metrics of docs/evaluation.md, computed from plain data: the truth, the
// truth tags of the frames' detections and the exported scenes (with provenance) at the seqs
// needed. Pure: no database, no engine; the same inputs always give the same report.
//
// Definitions (docs/evaluation.md), and the choices the contract leaves open:
// - A node's truth is the most frequent truth tag among the detections of its provenance (ties:
//   the truth seen earliest, by (seq, index)); a node with none is a phantom.
// - Live nodes are those of an export (persistent or uncertain). Support-layer nodes with an
//   empty provenance come from the prior map, not from perception, and are not scored.
// - Position match: box centres within kPositionTolerance.
// - "detections" counts object-layer truths (the paper's table); surfaces are counted apart in
//   "support_detections". final and history score every layer; final_objects the object layer.
// - deletions and updates judge an event on the scene right after the last frame before the
//   object's next event (or the last frame), and count only events whose place was in view at
//   least once from the event up to that next event (TruthEvent::in_view_seqs).
// - updates_same_id: the node that was the object's match just before the move (else its
//   lowest-id live node) is the one at the new place.
// - false_deletions (beyond the contract): how many times an object that stayed where it was lost
//   its last live node between two frames: the price of deleting on too little evidence.
// - identity_purity (beyond the contract, issue #19): per node ever live, with its provenance as
//   last exported, the share of its observations (truth-tagged or false detections) whose truth
//   is the node's truth; phantoms are left out. Reported over the nodes with at least
//   kPurityMinObservations observations: the minimum, the pooled share and the count below
//   kPurityTarget. A node that flip-flops between two look-alikes is right by F1 and impure here.
// - kept_while_occluded (beyond the contract, issue #19): of the frames at which an object stood
//   where it was, inside the frustum but hidden (TruthEvent::occluded_seqs) and had a live node
//   of its truth at its place just before, how many still have one right after.
// - found_within_3_frames (beyond the contract, issue #19): of the object-layer truths ever
//   detected, how many have a live node of their truth at their place in one of the scenes
//   after their first detection's frame and the two frames after it. found_within_3_clear: the
//   same from the first clear view of each placed object (TruthEvent::clear_seq), the issue's
//   wording; a detection from a glimpse waits for its confirmation, a clear view need not.
#pragma once

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "engine/base/geometry.h"
#include "eval/truth.h"

namespace lost3dsg::sim {

inline constexpr double kPositionTolerance = 0.3;  //!< metres between box centres
inline constexpr int kPurityMinObservations = 5;   //!< nodes with fewer are not judged
inline constexpr double kPurityTarget = 0.98;      //!< a node below it counts as impure
inline constexpr int kFoundWithinFrames = 3;       //!< the first detection's frame included

struct NodeSnapshot {
  std::int64_t id = 0;
  bool support = false;    //!< a node of the support layer
  bool uncertain = false;  //!< live either way
  Box box;
  std::vector<std::pair<std::int64_t, int>> provenance;  //!< [seq, detection index]
  bool operator==(const NodeSnapshot&) const = default;
};

//! The live nodes of one exported scene, ordered by id.
struct SceneSnapshot {
  std::vector<NodeSnapshot> nodes;
  bool operator==(const SceneSnapshot&) const = default;
};

//! The live nodes of a scene export (docs/export-format.md; exported with provenance).
//! Throws std::invalid_argument naming the path of a missing or mistyped field.
SceneSnapshot snapshot_from_export(const nlohmann::json& scene);

//! (seq, detection index) -> truth id, for the truth-tagged detections of the frames.
using DetectionTruths = std::map<std::pair<std::int64_t, int>, std::string>;

//! What a run produced.
struct RunRecord {
  DetectionTruths detections;
  std::map<std::int64_t, SceneSnapshot> live;     //!< after every frame, by frame seq
  std::map<std::int64_t, SceneSnapshot> history;  //!< exported afterwards at sampled seqs
};

struct Count {
  int hit = 0;
  int total = 0;
};

struct Score {
  int tp = 0, fp = 0, fn = 0;
  double precision = 1, recall = 1, f1 = 1;  //!< 1 for an empty scene against an empty truth
};

//! How pure the nodes' identities are (kPurityMinObservations or more observations each).
struct Purity {
  int nodes = 0;            //!< nodes judged
  double min = 1;           //!< the lowest node's share; 1 when no node is judged
  double pooled = 1;        //!< majority observations / observations, over the judged nodes
  int below_target = 0;     //!< judged nodes below kPurityTarget
  std::int64_t worst = -1;  //!< the id of the lowest node, -1 when none
  bool operator==(const Purity&) const = default;
};

//! How one remove or move event was judged.
struct EventOutcome {
  std::size_t event = 0;   //!< index into Truth::events
  bool evaluated = false;  //!< its place was in view after it
  bool hit = false;
  bool same_id = false;  //!< moves only
  int live_nodes = 0;    //!< live nodes of the object's truth at judgement
};

struct Report {
  std::string scenario;
  Count detections, support_detections, deletions, updates, updates_same_id;
  int false_deletions = 0;
  Purity identity_purity;
  Count found_within_3_frames, found_within_3_clear;
  Count kept_while_occluded;
  Score final, final_objects;
  std::vector<std::pair<std::int64_t, Score>> history;  //!< by sampled seq
  double history_f1 = 1;                                //!< mean of history's f1
  int history_consistent = 0;  //!< sampled seqs whose export equals the live one
  std::vector<EventOutcome> events;
  std::vector<std::string> never_noded;  //!< detected objects that never had a node of theirs
};

//! Evenly spaced seqs among `frame_seqs` (ascending), the last one included; all if fewer.
std::vector<std::int64_t> sample_seqs(const std::vector<std::int64_t>& frame_seqs, int count);

//! Computes every metric. `run.live` must hold a snapshot for every frame seq (the last one is
//! "the end"); events without in_view_seqs count as never in view. Throws std::invalid_argument
//! when run.live is empty.
Report evaluate(const Truth& truth, const RunRecord& run);

//! The report as docs/evaluation.md's JSON (plus events, history and final_objects).
nlohmann::json to_json(const Report& report, const Truth& truth);

}  // namespace lost3dsg::sim
