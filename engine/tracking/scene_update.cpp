#include "engine/tracking/scene_update.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <limits>
#include <map>
#include <set>

#include "engine/store/embedding_cache.h"
#include "engine/store/scene_graph.h"
#include "engine/store/scene_reader.h"
#include "engine/tracking/assignment.h"
#include "engine/tracking/hierarchy.h"
#include "engine/tracking/node_index.h"
#include "engine/tracking/visibility.h"

namespace lost3dsg {

namespace {

using nlohmann::json;

// ---------------------------------------------------------------------------------------------
// Per-source stream state.

//! Every source, and those first seen later, switch to `mode`; returns the switches it made.
std::vector<ModeSwitch> switch_every_source(Store& store, Mode mode) {
  std::vector<ModeSwitch> switched;
  for (const auto& [source, from] : store.source_modes()) {
    if (from != mode) switched.push_back({source, from, mode});
  }
  const Mode database_from = store.database_mode();
  if (database_from != mode) switched.push_back({std::nullopt, database_from, mode});
  store.set_every_mode(mode);
  return switched;
}

// ---------------------------------------------------------------------------------------------
// Formatting for reasons and details.

std::string lower(std::string text) {
  for (char& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return text;
}

std::string fixed(double value, int digits = 2) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.*f", digits, value);
  return buffer;
}

json box_json(const Box& box) {
  return {{"min", {box.min.x(), box.min.y(), box.min.z()}},
          {"max", {box.max.x(), box.max.y(), box.max.z()}}};
}

json camera_json(const Camera& camera) {
  Eigen::Vector3d t = camera.world_T_camera.translation();
  Eigen::Quaterniond q(camera.world_T_camera.rotation());
  const Intrinsics& k = camera.intrinsics;
  return {{"position", {t.x(), t.y(), t.z()}},
          {"orientation", {q.x(), q.y(), q.z(), q.w()}},
          {"intrinsics",
           {{"width", k.width},
            {"height", k.height},
            {"fx", k.fx},
            {"fy", k.fy},
            {"cx", k.cx},
            {"cy", k.cy}}},
          {"range", {camera.near, camera.far}}};
}

//! "LSF 0.91 (label 1.00, colour 0.97, material -, description 0.78)"
std::string describe(const LsfComponents& c) {
  std::string text = "LSF " + (c.total ? fixed(*c.total) : std::string("-")) + " (";
  for (std::size_t i = 0; i < c.parts.size(); ++i) {
    text += std::string(i ? ", " : "") + std::string(kLsfPartNames[i]) + " " +
            (c.parts[i].similarity ? fixed(*c.parts[i].similarity) : std::string("-"));
  }
  return text + ")";
}

json components_json(const LsfComponents& c) {
  json j = {{"lsf", c.total ? json(*c.total) : json()}};
  for (std::size_t i = 0; i < c.parts.size(); ++i) {
    j[std::string(kLsfPartNames[i])] =
        c.parts[i].similarity ? json(*c.parts[i].similarity) : json();
  }
  return j;
}

MatchScore match_score(const LsfComponents& c) {
  auto part = [&](LsfPart p) { return c[p].similarity; };
  return {c.total, part(LsfPart::label), part(LsfPart::colour), part(LsfPart::material),
          part(LsfPart::description)};
}

double box_diagonal(const Box& box) { return box.size().norm(); }

// ---------------------------------------------------------------------------------------------
// What the updater knows about a node between frames.

struct Vote {
  std::int64_t votes = 0;
  std::int64_t last_rev = 0;
};

constexpr const char* kVotedAttributes[] = {"label", "color", "material"};

struct Tracked {
  Node node;
  int misses = 0;  // consecutive frames in view and not detected
  // Live: a node seen far away that may be this one, moved. Removed: the node it was merged into.
  std::optional<std::int64_t> moved_to;
  std::vector<float> description;  // unit mean of the descriptions' embeddings; empty: none
  std::int64_t description_count = 0;
  Box box_mean;         // running mean of the detections' boxes at its place
  int box_samples = 0;  // detections in box_mean (at most box_window); 0: none yet
  // Revisions of the first and last detections: the one order of all sources' frames (seqs are
  // per source). 0: never detected.
  std::int64_t first_seen_rev = 0, last_seen_rev = 0;
  std::map<std::string, Vote> votes[3];  // per kVotedAttributes: value -> votes
  LsfAttributes attributes;              // encoded label, colour, material (+ description view)

  const LsfAttributes& lsf_view() {
    attributes.description = description;
    return attributes;
  }
  void encode(AttributeMemo& memo) {
    attributes.label = memo.term(node.label);
    attributes.colour = memo.colour(node.color.value_or(""));
    attributes.material = memo.term(node.material.value_or(""));
  }
};

// A detection with its attributes encoded once. attributes.description views `description`:
// after a copy, bind() points it at the copy's own vector.
struct Encoded {
  Detection detection;
  Layer layer;
  std::vector<float> description;
  LsfAttributes attributes;

  const LsfAttributes& bind() {
    attributes.description = description;
    return attributes;
  }
};

// A low-confidence detection that matched nothing: it becomes a node only when a second
// detection confirms it (a false detection is rarely repeated at the same place).
struct Pending {
  Encoded encoded;
  std::int64_t observation;  // its row in `observations`, decision "pending"
  std::int64_t rev;
  std::int64_t seq;
};

// What the association decided for one detection.
struct Decision {
  enum class Kind { kSpawn, kUpdate, kMove, kRecover, kReplace, kDrop } kind = Kind::kSpawn;
  std::size_t node = 0;      // index into State::nodes (update, move, recover, replace)
  LsfComponents components;  // against that node (or the best node, for a spawn)
  double distance = 0;       // between centres
  std::optional<std::int64_t> best_other;  // spawn: the best node that did not match
  bool ambiguous_move = false;      // spawn beside a look-alike far away: mark `node` uncertain
  bool far = false;                 // matched beyond the node's near gate (a move)
  bool place_only = false;          // matched at the node's place on the place alone
  std::optional<std::size_t> link;  // spawn: the far node it may be, moved (its moved_to)
};

// The label a detection votes for: none when it matched on the place alone (another object
// put there with a failed VLM call must not rename the node).
std::optional<std::string> voted_label(const Encoded& e, const Decision* decision) {
  if (decision && decision->place_only) return std::nullopt;
  return e.detection.label;
}

}  // namespace

// ---------------------------------------------------------------------------------------------

struct SceneUpdater::State {
  Store& store;
  UpdateConfig config;
  SimilarityModels models;
  LsfOptions options;
  std::unique_ptr<CachedEncoder> encoder;  // null without a sentence model
  std::vector<Tracked> nodes;              // live nodes, and removed ones that may come back
  std::vector<Pending> pending;            // detections waiting for confirmation
  NodeIndex index[3];                      // `nodes` by place and label, per Layer
  AttributeMemo attribute_memo;            // labels, colours and materials, encoded

  State(Store& s, UpdateConfig c, SimilarityModels m)
      : store(s),
        config(std::move(c)),
        models(std::move(m)),
        options(lsf_options(config.lsf)),
        attribute_memo(models.lexicon()) {
    config.validate();
    if (models.sentences())
      encoder = std::make_unique<CachedEncoder>(store.db(), *models.sentences());
    load();
  }

  void load();
  //! After a failed revision: the database rolled back, so the state is read again from it.
  void reload();
  //! Files nodes[n] in the index under its current box and label.
  void file(std::size_t n);
  //! Indices of the nodes of `e`'s layer that may be candidates: near its box, or labelled alike.
  std::vector<std::size_t> near_candidates(const Encoded& e) const;
  std::vector<std::size_t> far_candidates(Layer layer, const LsfAttributes& attributes);
  ApplyResult apply_frame(const Frame& frame);
  ApplyResult apply_map(const MapUpdate& map);
  ApplyResult apply_mode(const ModeChange& change);

  std::vector<Encoded> encode(std::vector<Detection> detections);
  bool needs_confirmation(const Detection& detection) const;
  std::optional<std::size_t> confirming(const Encoded& detection);
  void expire_pending(RevisionWriter& writer, const Frame& frame, std::int64_t rev);
  Layer layer_of(const Detection& detection) const;
  //! The association `rule` chooses (std::visit over config.association).
  std::vector<Decision> associate(std::vector<Encoded>& detections, Mode mode,
                                  const OursAssociation& rule);
  std::vector<Decision> associate(std::vector<Encoded>& detections, Mode mode,
                                  const PaperAssociation& rule);
  //! `decision`: how the detection was matched to the node (none: it spawned the node).
  void observe(Tracked& tracked, const Encoded& detection, std::int64_t seq, std::int64_t rev,
               const Decision* decision);
  //! The node's description text, given a detection with another: ours keeps the text whose
  //! embedding is nearer the node's mean embedding (a paraphrase is not a change of the node);
  //! the paper, or without embeddings, the latest text.
  void choose_description(Tracked& tracked, const Encoded& detection);
  //! Stores what a detection (matched by `decision`; none: a spawn) added to the node's
  //! aggregates: votes, mean embedding, mean box.
  void write_aggregates(RevisionWriter& writer, Tracked& tracked, const Encoded& detection,
                        const Decision* decision);
  //! Adds a detection's box to the node's mean box (started again at a new place: a move, or a
  //! centre beyond half a box diagonal from the mean's) and moves the node's box to the mean when
  //! it drifted by more than box_tolerance.
  void follow_box(Tracked& tracked, const Box& seen, bool new_place) const;
  std::vector<Node> live_parents() const;
  void reparent(Tracked& tracked);
  void link_move(RevisionWriter& writer, Tracked& tracked, std::optional<std::int64_t> moved_to);
  //! Seen, merged or removed: no misses, written only when there were some (most sightings).
  void clear_misses(RevisionWriter& writer, Tracked& tracked);
  void merge_moved(RevisionWriter& writer, std::size_t index, std::size_t found,
                   const std::string& why);
  struct SameObject {
    std::size_t node;
    LsfComponents components;
  };
  //! `within`: the later node was first seen at most this many frames after the earlier one
  //! was last seen.
  std::optional<SameObject> same_object(std::size_t index, bool among_removed,
                                        std::optional<std::int64_t> within);
  void remove(RevisionWriter& writer, std::size_t index, const std::string& reason,
              const json& details);
  //! The evidence of absence `rule` chooses (std::visit over config.absence).
  void prune(RevisionWriter& writer, const Frame& frame, const std::vector<bool>& seen,
             const FrustumAbsence& rule);
  void prune(RevisionWriter& writer, const Frame& frame, const std::vector<bool>& seen,
             const PaperVolumeAbsence& rule);

  bool live(const Tracked& t) const { return t.node.state != NodeState::kRemoved; }
  //! "At the node's place": centres within this distance, for boxes of these diagonals.
  double near_gate(double diagonal, double other_diagonal) const {
    return config.match.near_gate +
           config.match.near_gate_per_size * std::max(diagonal, other_diagonal);
  }
  //! The box's visibility in a frame with a camera, by the config's view options.
  Visibility visibility_in(const Box& box, const Frame& frame) const {
    const DepthGrid* depth = config.view.occlusion && frame.depth ? &*frame.depth : nullptr;
    return visibility_of(box, *frame.camera, depth, visibility_rule(config.view));
  }
};

void SceneUpdater::State::reload() {
  nodes.clear();
  pending.clear();
  for (NodeIndex& i : index) i.clear();
  load();
}

void SceneUpdater::State::file(std::size_t n) {
  const Node& node = nodes[n].node;
  index[static_cast<int>(node.layer)].place(n, node.box, lower(node.label), nodes[n].description);
}

std::vector<std::size_t> SceneUpdater::State::near_candidates(const Encoded& e) const {
  const NodeIndex& same_layer = index[static_cast<int>(e.layer)];
  const double reach = near_gate(same_layer.max_diagonal(), box_diagonal(e.detection.box));
  std::vector<std::size_t> pool = same_layer.near(e.detection.box.center(), reach);
  std::sort(pool.begin(), pool.end());
  return pool;
}

std::vector<std::size_t> SceneUpdater::State::far_candidates(Layer layer,
                                                             const LsfAttributes& attributes) {
  // A move, or a link to one: when both sides have a description it must agree
  // (tau_move_description), and the embedding index finds exactly those nodes. Nodes without a
  // description, or a detection without one, fall back to the label.
  const NodeIndex& same_layer = index[static_cast<int>(layer)];
  const bool by_description = !attributes.description.empty();
  std::vector<std::size_t> pool;
  if (by_description) {
    pool = same_layer.described_like(attributes.description,
                                     static_cast<float>(config.match.tau_move_description));
  }
  auto label_alike = [&](const std::string& label) {
    const auto similarity =
        compare_terms(attributes.label, attribute_memo.term(label), options).similarity;
    return similarity && *similarity >= config.match.move_min_label_similarity;
  };
  if (by_description) {
    for (std::size_t n : same_layer.undescribed()) {
      if (label_alike(lower(nodes[n].node.label))) pool.push_back(n);
    }
  } else {
    for (const auto& [label, members] : same_layer.by_label()) {
      if (label_alike(label)) pool.insert(pool.end(), members.begin(), members.end());
    }
  }
  std::sort(pool.begin(), pool.end());
  return pool;
}

// Everything a running updater holds is read back, so that a restarted one continues exactly as an
// uninterrupted one would: every node, removed ones included (a running updater keeps them all:
// they may be recovered or re-identified however long ago they went), and every pending detection.
void SceneUpdater::State::load() {
  const SceneReader reader(store);
  const std::vector<Node> all = reader.all_nodes();
  const std::vector<NodeEvidence> evidence = reader.node_evidence();
  for (std::size_t i = 0; i < all.size(); ++i) {
    const NodeEvidence& e = evidence[i];
    Tracked tracked;
    tracked.node = all[i];
    tracked.misses = e.misses;
    tracked.moved_to = e.moved_to;
    if (e.box_mean) {
      tracked.box_mean = *e.box_mean;
      tracked.box_samples = e.box_samples;
    }
    tracked.first_seen_rev = e.first_seen_rev.value_or(0);
    tracked.last_seen_rev = e.last_seen_rev.value_or(0);
    // Vectors of another model than the current one are never compared: the node starts over.
    if (encoder && !e.embedding.empty() && e.embedding_model == encoder->model_id()) {
      tracked.description_count = e.embedding_count;
      tracked.description = e.embedding;
    }
    for (const NodeEvidence::Vote& vote : e.votes) {
      for (int a = 0; a < 3; ++a) {
        if (vote.attribute == kVotedAttributes[a]) {
          tracked.votes[a][vote.value] = {vote.votes, vote.last_rev};
        }
      }
    }
    nodes.push_back(std::move(tracked));
  }
  for (std::size_t n = 0; n < nodes.size(); ++n) {
    nodes[n].encode(attribute_memo);
    file(n);
  }

  std::vector<StoredObservation> stored = reader.pending_observations();
  std::vector<Detection> detections;
  for (const StoredObservation& o : stored) detections.push_back(o.detection);
  std::vector<Encoded> encoded = encode(std::move(detections));
  for (std::size_t i = 0; i < stored.size(); ++i) {
    pending.push_back({std::move(encoded[i]), stored[i].id, stored[i].rev, stored[i].seq});
    pending.back().encoded.bind();
  }
}

Layer SceneUpdater::State::layer_of(const Detection& detection) const {
  if (detection.layer) return *detection.layer;
  const auto& labels = config.hierarchy.support_labels;
  return std::find(labels.begin(), labels.end(), lower(detection.label)) != labels.end()
             ? Layer::kSupport
             : Layer::kObject;
}

std::vector<Encoded> SceneUpdater::State::encode(std::vector<Detection> detections) {
  std::vector<Encoded> encoded;
  std::vector<std::string> texts;
  for (Detection& d : detections) {
    if (d.description && encoder) texts.push_back(*d.description);
    LsfAttributes attributes{attribute_memo.term(d.label),
                             attribute_memo.colour(d.color.value_or("")),
                             attribute_memo.term(d.material.value_or("")),
                             {}};
    const Layer layer = layer_of(d);
    encoded.push_back({std::move(d), layer, {}, attributes});
  }
  if (!texts.empty()) {
    std::vector<std::vector<float>> vectors = encoder->embed(texts);
    std::size_t next = 0;
    for (Encoded& e : encoded) {
      if (e.detection.description) e.description = std::move(vectors[next++]);
    }
  }
  for (Encoded& e : encoded) e.bind();
  return encoded;
}

bool SceneUpdater::State::needs_confirmation(const Detection& detection) const {
  return detection.confidence && *detection.confidence < config.confirmation.below_confidence;
}

// The pending detection that `e` confirms: same layer, at its place, LSF >= tau_near.
std::optional<std::size_t> SceneUpdater::State::confirming(const Encoded& e) {
  std::optional<std::size_t> best;
  double best_total = 0;
  for (std::size_t p = 0; p < pending.size(); ++p) {
    Encoded& candidate = pending[p].encoded;
    if (candidate.layer != e.layer) continue;
    const double distance = (candidate.detection.box.center() - e.detection.box.center()).norm();
    const double gate =
        near_gate(box_diagonal(candidate.detection.box), box_diagonal(e.detection.box));
    if (distance > gate) continue;
    LsfComponents c = lsf(e.attributes, candidate.bind(), options);
    if (c.total && *c.total >= config.match.tau_near && (!best || *c.total > best_total)) {
      best = p;
      best_total = *c.total;
    }
  }
  return best;
}

// A pending detection lapses when its place is in view again without it (tracking or not: it is
// not a node yet), or after confirm_within revisions.
void SceneUpdater::State::expire_pending(RevisionWriter& writer, const Frame& frame,
                                         std::int64_t rev) {
  std::erase_if(pending, [&](const Pending& p) {
    if (p.rev == rev) return false;
    const bool lapsed = rev - p.rev > config.confirmation.within ||
                        (frame.camera && in_view(visibility_in(p.encoded.detection.box, frame)));
    if (lapsed) writer.resolve_observation(p.observation, std::nullopt, "unconfirmed");
    return lapsed;
  });
}

// Ours: candidates at the node's place (spatially gated) or, for a clear semantic match, far
// from it (a move); one-to-one by maximal total utility, at the nodes' places first, then far.
std::vector<Decision> SceneUpdater::State::associate(std::vector<Encoded>& detections, Mode mode,
                                                     const OursAssociation& rule) {
  const MatchConfig& match = config.match;
  struct Candidate {
    std::size_t node;
    LsfComponents components;
    double distance;
    double closeness;  // 1 at the node's centre, 0 at the gate
    bool near;
    bool place_only = false;  // admitted on the place alone, not on the LSF
  };
  std::vector<std::vector<Candidate>> candidates(detections.size());
  std::vector<Decision> decisions(detections.size());
  // Per detection, the far live node most like it (LSF >= tau_move) even when it cannot claim a
  // move: if the detection spawns, that node may be it, moved.
  std::vector<std::optional<Candidate>> maybe_moved(detections.size());
  std::map<std::size_t, std::size_t> column_of;  // node index -> column
  std::vector<std::size_t> columns;
  std::vector<std::optional<double>> best_total(detections.size());
  std::vector<std::set<std::size_t>> considered(detections.size());
  const bool far_too = mode == Mode::kTracking || rule.moves_in_exploration;
  auto consider = [&](std::size_t d, std::size_t n) {
    if (!considered[d].insert(n).second) return;
    const Encoded& e = detections[d];
    auto add = [&](const Candidate& candidate) {
      if (!column_of.count(candidate.node)) {
        column_of[candidate.node] = columns.size();
        columns.push_back(candidate.node);
      }
      candidates[d].push_back(candidate);
    };
    Tracked& t = nodes[n];
    if (!live(t) && t.moved_to) return;
    LsfComponents c = lsf(e.attributes, t.lsf_view(), options);
    const double distance = (t.node.box.center() - e.detection.box.center()).norm();
    const double gate = near_gate(box_diagonal(t.node.box), box_diagonal(e.detection.box));
    const bool near = distance <= gate;
    // No semantic evidence, or only labels on the node's box (a failed VLM call: a detector's
    // labels of one object vary, "tea cup" for a mug, and word vectors rank them no better): the
    // place alone may match a persistent node; it never moves or brings back a node.
    const bool only_labels = !c[LsfPart::colour].similarity && !c[LsfPart::material].similarity &&
                             !c[LsfPart::description].similarity;
    const bool persistent = t.node.state == NodeState::kPersistent;
    const bool on_its_box = persistent && only_labels && rule.label_only_place_iou > 0 &&
                            iou(t.node.box, e.detection.box) >= rule.label_only_place_iou;
    if (!c.total || on_its_box) {
      const bool place_only = !c.total || *c.total < match.tau_near;
      if (near && persistent) {
        add({n, c, distance, std::max(0.0, 1.0 - distance / gate), true, place_only});
      }
      return;
    }
    if (!best_total[d] || *c.total > *best_total[d]) {
      best_total[d] = c.total;
      decisions[d].best_other = t.node.id;
      decisions[d].components = c;
      decisions[d].distance = distance;
    }
    // The map's fixed surfaces match only at their place. A removed node may come back far
    // from it: the object was moved while unobserved and its old place was seen empty.
    // Exploration assumes a static world (the paper's premise): nothing moves while mapping.
    const bool may_move = !t.node.name && (live(t) || rule.recover_removed) && far_too;
    const double tau = t.node.state == NodeState::kPersistent ? match.tau_near : match.tau_recover;
    // A far match claims a move: the description, which tells look-alikes apart, must agree.
    const std::optional<double> described = c[LsfPart::description].similarity;
    // What it is and how it is described both disagree: another object at its place.
    const std::optional<double> named = c[LsfPart::label].similarity;
    const bool unlike = named && described && *named < rule.near_min_agreement &&
                        *described < rule.near_min_agreement;
    const bool admissible = near ? *c.total >= tau && !unlike
                                 : may_move && *c.total >= rule.tau_move && described &&
                                       *described >= match.tau_move_description;
    const Candidate candidate{n, c, distance, std::max(0.0, 1.0 - distance / gate), near};
    if (admissible) add(candidate);
    if (!near && may_move && live(t) && *c.total >= rule.tau_move &&
        (!described || *described >= match.tau_move_description) &&
        (!maybe_moved[d] || *c.total > *maybe_moved[d]->components.total)) {
      maybe_moved[d] = candidate;
    }
  };
  // One to one by maximal total utility, over the candidates `allowed` admits, between the
  // detections not yet paired and the nodes not yet taken.
  std::vector<std::optional<std::size_t>> paired(detections.size());  // node index
  std::vector<bool> taken(nodes.size(), false);
  // Per detection, the node of a near pair that was undone (weak_near_yields): in the second
  // round it counts as far, with a lead of move_ambiguity_margin.
  std::vector<std::optional<std::size_t>> yielded(detections.size());
  auto pair_up = [&](auto allowed) {
    std::vector<std::vector<std::optional<double>>> utility(
        detections.size(), std::vector<std::optional<double>>(columns.size()));
    for (std::size_t d = 0; d < detections.size(); ++d) {
      if (paired[d]) continue;
      for (const Candidate& c : candidates[d]) {
        if (!allowed(c) || taken[c.node]) continue;
        const double semantic = c.components.total.value_or(0.0);
        utility[d][column_of[c.node]] =
            c.node == yielded[d] ? semantic + match.move_ambiguity_margin
            : c.near             ? 1.0 + semantic + rule.spatial_weight * c.closeness
                                 : semantic;
      }
    }
    const std::vector<std::optional<std::size_t>> assigned = assign_one_to_one(utility);
    for (std::size_t d = 0; d < detections.size(); ++d) {
      if (!assigned[d]) continue;
      paired[d] = columns[*assigned[d]];
      taken[*paired[d]] = true;
    }
  };
  auto candidate_of = [&](std::size_t d, std::size_t n) -> const Candidate& {
    return *std::find_if(candidates[d].begin(), candidates[d].end(),
                         [&](const Candidate& c) { return c.node == n; });
  };
  // A detection is paired at its place when it can be; only the detections left over look far
  // (a move): in a tracking frame that is few of them, and the far search reads every
  // description embedding of the layer.
  for (std::size_t d = 0; d < detections.size(); ++d) {
    for (std::size_t n : near_candidates(detections[d])) consider(d, n);
  }
  pair_up([](const Candidate& c) { return c.near; });
  if (far_too) {
    for (std::size_t d = 0; d < detections.size(); ++d) {
      if (rule.weak_near_yields && paired[d]) {
        // Paired at a node's place, but weakly and disagreeing on what the object is: a node
        // elsewhere may be it (an object put where another one was, not yet seen gone).
        const LsfComponents& c = candidate_of(d, *paired[d]).components;
        const std::optional<double> named = c[LsfPart::label].similarity;
        if (c.total && *c.total < rule.tau_move && named && *named < rule.near_min_agreement) {
          yielded[d] = paired[d];
          taken[*paired[d]] = false;
          paired[d].reset();
        }
      }
      if (paired[d]) continue;
      for (std::size_t n : far_candidates(detections[d].layer, detections[d].attributes)) {
        consider(d, n);
      }
    }
    pair_up([](const Candidate&) { return true; });
  }
  for (std::size_t d = 0; d < detections.size(); ++d) {
    Decision& decision = decisions[d];
    if (!paired[d]) {
      const auto& confidence = detections[d].detection.confidence;
      decision.kind = confidence && *confidence < rule.spawn_min_confidence
                          ? Decision::Kind::kDrop
                          : Decision::Kind::kSpawn;
      if (maybe_moved[d] && !taken[maybe_moved[d]->node]) decision.link = maybe_moved[d]->node;
      continue;
    }
    const std::size_t n = *paired[d];
    const Candidate& chosen = candidate_of(d, n);
    decision.node = n;
    decision.components = chosen.components;
    decision.distance = chosen.distance;
    decision.best_other.reset();
    decision.far = !chosen.near;
    decision.place_only = chosen.place_only;
    const bool was_lost = nodes[n].node.state != NodeState::kPersistent;
    if (chosen.near) {
      decision.kind = was_lost ? Decision::Kind::kRecover : Decision::Kind::kUpdate;
      continue;
    }
    // A far match moves the node only when no other free node is about as similar: with a
    // look-alike around, the detection is a new node and the matched node's place is doubtful.
    const double bar =
        std::max(rule.tau_move, *chosen.components.total - match.move_ambiguity_margin);
    for (const Candidate& other : candidates[d]) {
      if (other.node != n && !taken[other.node] && other.components.total.value_or(0.0) >= bar) {
        decision.ambiguous_move = true;
        decision.best_other = nodes[other.node].node.id;
      }
    }
    decision.kind = decision.ambiguous_move ? Decision::Kind::kSpawn
                    : live(nodes[n])        ? Decision::Kind::kMove
                                            : Decision::Kind::kRecover;
    if (decision.ambiguous_move && live(nodes[n])) decision.link = n;
  }
  return decisions;
}

// The paper: exploration updates the first persistent object with LSF > tau and enough overlap;
// tracking takes the best LSF > tau among persistent objects with a description embedding and
// keeps it only if the boxes overlap, else replaces it by a new node.
std::vector<Decision> SceneUpdater::State::associate(std::vector<Encoded>& detections, Mode mode,
                                                     const PaperAssociation& rule) {
  std::vector<Decision> decisions(detections.size());
  for (std::size_t d = 0; d < detections.size(); ++d) {
    const Encoded& e = detections[d];
    Decision& decision = decisions[d];
    decision.kind = Decision::Kind::kSpawn;
    std::optional<double> best;
    for (std::size_t n = 0; n < nodes.size(); ++n) {
      Tracked& t = nodes[n];
      if (t.node.state != NodeState::kPersistent || t.node.layer != e.layer || t.node.name)
        continue;
      if (mode == Mode::kTracking && t.description.empty()) continue;
      LsfComponents c = lsf(e.attributes, t.lsf_view(), options);
      if (!c.total || *c.total <= rule.tau) continue;
      if (mode == Mode::kExploration) {
        if (iou(t.node.box, e.detection.box) < rule.exploration_iou) continue;
        decision = Decision{};
        decision.kind = Decision::Kind::kUpdate;
        decision.node = n;
        decision.components = c;
        break;  // the first, not the best
      }
      if (!best || *c.total > *best) {
        best = c.total;
        decision = Decision{};
        decision.kind = Decision::Kind::kUpdate;
        decision.node = n;
        decision.components = c;
      }
    }
    if (decision.kind == Decision::Kind::kUpdate) {
      const Box& old_box = nodes[decision.node].node.box;
      decision.distance = (old_box.center() - e.detection.box.center()).norm();
      if (mode == Mode::kTracking && iou(old_box, e.detection.box) < rule.tracking_iou) {
        decision.kind = Decision::Kind::kReplace;
      }
    }
  }
  return decisions;
}

void SceneUpdater::State::follow_box(Tracked& tracked, const Box& seen, bool new_place) const {
  Box& mean = tracked.box_mean;
  // A box whose centre is beyond half a diagonal from the mean's is elsewhere (a nudge), not
  // jitter; a test of overlap instead would start over at every frame for a flat object.
  const double reach = 0.5 * std::max(mean.size().norm(), seen.size().norm());
  const bool start =
      new_place || tracked.box_samples == 0 || (seen.center() - mean.center()).norm() > reach;
  if (start) {
    mean = seen;
    tracked.box_samples = 1;
  } else {
    tracked.box_samples = std::min(tracked.box_samples + 1, config.box.window);
    const double weight = 1.0 / tracked.box_samples;
    mean.min += weight * (seen.min - mean.min);
    mean.max += weight * (seen.max - mean.max);
  }
  Box& box = tracked.node.box;
  const double drift = std::max((mean.min - box.min).cwiseAbs().maxCoeff(),
                                (mean.max - box.max).cwiseAbs().maxCoeff());
  if (start || drift > config.box.tolerance) box = mean;
}

void SceneUpdater::State::observe(Tracked& tracked, const Encoded& e, std::int64_t seq,
                                  std::int64_t rev, const Decision* decision) {
  const Detection& d = e.detection;
  Node& node = tracked.node;
  // A move, or a recovery far away, puts the node at a new place.
  const bool new_place =
      decision && (decision->kind == Decision::Kind::kMove ||
                   (decision->kind == Decision::Kind::kRecover && decision->far));
  if (!node.name) follow_box(tracked, d.box, new_place);  // the map's boxes are authoritative
  if (!node.first_seen_seq) node.first_seen_seq = seq;
  node.last_seen_seq = seq;
  if (!tracked.first_seen_rev) tracked.first_seen_rev = rev;
  tracked.last_seen_rev = rev;
  ++node.observations;
  const std::optional<std::string> observed[3] = {voted_label(e, decision), d.color, d.material};
  for (int a = 0; a < 3; ++a) {
    if (!observed[a]) continue;
    Vote& vote = tracked.votes[a][*observed[a]];
    ++vote.votes;
    vote.last_rev = rev;
    std::string value = *observed[a];
    if (config.attributes.aggregate) {
      // The majority, ties to the most recent.
      auto best = std::max_element(tracked.votes[a].begin(), tracked.votes[a].end(),
                                   [](const auto& x, const auto& y) {
                                     return std::pair(x.second.votes, x.second.last_rev) <
                                            std::pair(y.second.votes, y.second.last_rev);
                                   });
      value = best->first;
    }
    if (a == 0) node.label = value;
    if (a == 1) node.color = value;
    if (a == 2) node.material = value;
  }
  if (!e.description.empty()) {
    if (config.attributes.aggregate && tracked.description.size() == e.description.size()) {
      const double count = static_cast<double>(tracked.description_count);
      for (std::size_t i = 0; i < e.description.size(); ++i) {
        tracked.description[i] =
            static_cast<float>((tracked.description[i] * count + e.description[i]) / (count + 1));
      }
      l2_normalise(tracked.description);
      ++tracked.description_count;
    } else {
      tracked.description = e.description;
      tracked.description_count = 1;
    }
  }
  if (d.description && d.description != node.description) choose_description(tracked, e);
  tracked.encode(attribute_memo);
}

void SceneUpdater::State::choose_description(Tracked& tracked, const Encoded& e) {
  std::optional<std::string>& text = tracked.node.description;
  const std::vector<float>& mean = tracked.description;
  std::optional<std::vector<float>> current;
  if (config.attributes.aggregate && text && encoder && !e.description.empty()) {
    current = encoder->cached(*text);
  }
  if (current && current->size() == mean.size() && e.description.size() == mean.size()) {
    auto fit = [&](std::span<const float> v) {
      return compare_descriptions(v, mean, options).similarity.value_or(-1);
    };
    if (fit(e.description) <= fit(*current)) return;
  }
  text = e.detection.description;
}

void SceneUpdater::State::write_aggregates(RevisionWriter& writer, Tracked& tracked,
                                           const Encoded& e, const Decision* decision) {
  const Detection& d = e.detection;
  writer.vote(tracked.node.id, voted_label(e, decision), d.color, d.material);
  writer.set_seen_revisions(tracked.node.id, tracked.first_seen_rev, tracked.last_seen_rev);
  if (tracked.box_samples > 0) {
    writer.set_box_mean(tracked.node.id, tracked.box_mean, tracked.box_samples);
  }
  if (!e.description.empty() && encoder) {
    writer.set_embedding(tracked.node.id, encoder->model_id(), tracked.description_count,
                         tracked.description);
  }
}

// The nodes a parent can be (parent_for looks at rooms and surfaces only).
std::vector<Node> SceneUpdater::State::live_parents() const {
  std::vector<Node> result;
  for (const Tracked& t : nodes) {
    if (live(t) && t.node.layer != Layer::kObject) result.push_back(t.node);
  }
  return result;
}

void SceneUpdater::State::reparent(Tracked& tracked) {
  tracked.node.parent_id = parent_for(tracked.node, live_parents(), config.hierarchy);
}

void SceneUpdater::State::clear_misses(RevisionWriter& writer, Tracked& tracked) {
  if (tracked.misses == 0) return;
  tracked.misses = 0;
  writer.set_misses(tracked.node.id, 0);
}

void SceneUpdater::State::link_move(RevisionWriter& writer, Tracked& tracked,
                                    std::optional<std::int64_t> moved_to) {
  if (tracked.moved_to == moved_to) return;
  tracked.moved_to = moved_to;
  writer.set_moved_to(tracked.node.id, moved_to);
}

// `index`'s place was seen empty and `found` is the node it may have become: one object that
// moved. The old node takes the found node's place and keeps its id; the found node goes.
void SceneUpdater::State::merge_moved(RevisionWriter& writer, std::size_t index, std::size_t found,
                                      const std::string& why) {
  Tracked& old = nodes[index];
  const Tracked& twin = nodes[found];
  const Box from = old.node.box;
  old.node.box = twin.node.box;
  old.box_mean = twin.box_mean;
  old.box_samples = twin.box_samples;
  writer.set_box_mean(old.node.id, old.box_mean, old.box_samples);
  old.node.state = NodeState::kPersistent;
  old.node.last_seen_seq = twin.node.last_seen_seq;
  old.last_seen_rev = twin.last_seen_rev;
  writer.set_seen_revisions(old.node.id, old.first_seen_rev, old.last_seen_rev);
  old.node.observations += twin.node.observations;
  if (!twin.description.empty() && old.description.size() == twin.description.size()) {
    const auto n = static_cast<float>(old.description_count),
               m = static_cast<float>(twin.description_count);
    for (std::size_t i = 0; i < old.description.size(); ++i) {
      old.description[i] = (old.description[i] * n + twin.description[i] * m) / (n + m);
    }
    l2_normalise(old.description);
    old.description_count += twin.description_count;
    if (encoder) {
      writer.set_embedding(old.node.id, encoder->model_id(), old.description_count,
                           old.description);
    }
  }
  clear_misses(writer, old);
  link_move(writer, old, std::nullopt);
  reparent(old);
  file(index);
  const std::string twin_id = "#" + std::to_string(twin.node.id);
  writer.update(old.node, {EventKind::kMove,
                           why + ", and " + twin_id + ", seen " +
                               fixed((twin.node.box.center() - from.center()).norm()) +
                               " m away, may be it: the same object, moved",
                           std::nullopt,
                           {{"from", box_json(from)}, {"merged", twin.node.id}}});
  remove(writer, found, "the same object as #" + std::to_string(old.node.id) + ", which moved here",
         {{"merged_into", old.node.id}});
  link_move(writer, nodes[found], old.node.id);  // merged: it never comes back on its own
}

// An object seen at two places is one node, not two, when the evidence allows it: the one node
// (removed or live, as asked) described alike (reidentify_description, LSF >= tau_recover),
// never seen together with nodes[index], with none as close behind it (move_ambiguity_margin). A
// node described for the first time asks among the removed (an object moved while unobserved, first
// seen again by a failed VLM call, which cannot claim a move); so does a node in its first
// reidentify_within frames, among the nodes last seen at most that long before it (an object
// moved in sight, its old place seen empty before its new one, first seen there by a detection
// too noisy to bring its node back); a node being removed asks among the live (its object seen
// elsewhere by a detection too noisy to claim a move: its place now tells).
std::optional<SceneUpdater::State::SameObject> SceneUpdater::State::same_object(
    std::size_t index, bool among_removed, std::optional<std::int64_t> within) {
  Tracked& self = nodes[index];
  const LsfAttributes& attributes = self.lsf_view();
  std::optional<SameObject> best;
  double second_total = 0;
  for (std::size_t n : far_candidates(self.node.layer, attributes)) {
    Tracked& t = nodes[n];
    if (n == index || live(t) == among_removed || t.moved_to || t.node.name) continue;
    // Never seen together: the older's last sighting before the newer's first, in revisions.
    const Tracked& older = among_removed ? t : self;
    const Tracked& newer = among_removed ? self : t;
    if (!older.last_seen_rev || !newer.first_seen_rev ||
        older.last_seen_rev >= newer.first_seen_rev ||
        (within && newer.first_seen_rev - older.last_seen_rev > *within)) {
      continue;
    }
    const LsfComponents c = lsf(attributes, t.lsf_view(), options);
    const std::optional<double> described = c[LsfPart::description].similarity;
    if (!c.total || *c.total < config.match.tau_recover || !described ||
        *described < config.reidentify.description)
      continue;
    if (!best || *c.total > *best->components.total) {
      if (best) second_total = *best->components.total;
      best = SameObject{n, c};
    } else {
      second_total = std::max(second_total, *c.total);
    }
  }
  if (!best || *best->components.total - second_total < config.match.move_ambiguity_margin) {
    return std::nullopt;
  }
  return best;
}

void SceneUpdater::State::remove(RevisionWriter& writer, std::size_t index,
                                 const std::string& reason, const json& details) {
  Tracked& tracked = nodes[index];
  tracked.node.state = NodeState::kRemoved;
  clear_misses(writer, tracked);
  link_move(writer, tracked, std::nullopt);
  writer.remove(tracked.node.id, {EventKind::kRemove, reason, std::nullopt, details});
  // Whatever rested on it belongs elsewhere now.
  for (Tracked& child : nodes) {
    if (!live(child) || child.node.parent_id != tracked.node.id) continue;
    reparent(child);
    writer.update(child.node, {EventKind::kReparent,
                               "its surface #" + std::to_string(tracked.node.id) + " was removed",
                               std::nullopt, nullptr});
  }
}

void SceneUpdater::State::prune(RevisionWriter& writer, const Frame& frame,
                                const std::vector<bool>& seen, const FrustumAbsence& rule) {
  // Only nodes within the camera's range can be in view.
  const Eigen::Vector3d camera_at = frame.camera->world_T_camera.translation();
  std::vector<std::size_t> in_range;
  for (Layer layer : {Layer::kSupport, Layer::kObject}) {
    const NodeIndex& by_place = index[static_cast<int>(layer)];
    std::vector<std::size_t> found =
        by_place.near(camera_at, frame.camera->far + by_place.max_diagonal());
    in_range.insert(in_range.end(), found.begin(), found.end());
  }
  std::sort(in_range.begin(), in_range.end());
  for (std::size_t n : in_range) {
    Tracked& t = nodes[n];
    if (!live(t) || seen[n] || t.node.name) continue;
    const Visibility visibility = visibility_in(t.node.box, frame);
    if (!in_view(visibility)) continue;  // out of view or hidden: no evidence either way
    // Depth that passes through its place says more than a missed detection alone.
    t.misses += visibility == Visibility::kSeenThrough ? rule.seen_through_misses : 1;
    const bool uncertain = t.node.state == NodeState::kUncertain;
    const int limit = uncertain ? rule.uncertain_remove_after_misses : rule.remove_after_misses;
    if (t.misses < limit) {
      writer.set_misses(t.node.id, t.misses);
      continue;
    }
    std::string why = "in view and not detected in " + std::to_string(t.misses) +
                      " consecutive frames, the last at seq " + std::to_string(frame.seq) +
                      (uncertain ? " (it was uncertain)" : "");
    // The node it may have become: the far node linked to it, or one like it first seen since.
    std::optional<std::size_t> found;
    auto twin = std::find_if(nodes.begin(), nodes.end(), [&](const Tracked& other) {
      return t.moved_to && other.node.id == *t.moved_to && live(other);
    });
    if (twin != nodes.end()) {
      found = static_cast<std::size_t>(twin - nodes.begin());
    } else if (const auto alike =
                   config.reidentify.enabled ? same_object(n, false, std::nullopt) : std::nullopt) {
      found = alike->node;
      why += "; a node first seen since is like it: " + describe(alike->components);
    }
    if (found) {
      merge_moved(writer, n, *found, why);
    } else {
      remove(writer, n, why, {{"misses", t.misses}});
    }
  }
}

void SceneUpdater::State::prune(RevisionWriter& writer, const Frame& frame,
                                const std::vector<bool>& seen, const PaperVolumeAbsence& rule) {
  const Box volume = paper_visible_volume(*frame.camera, frame.depth ? &*frame.depth : nullptr,
                                          rule.near, rule.far);
  for (std::size_t n = 0; n < nodes.size(); ++n) {
    Tracked& t = nodes[n];
    if (!live(t) || seen[n] || t.node.name || !volume.contains(t.node.box.center())) continue;
    remove(writer, n,
           t.node.state == NodeState::kUncertain
               ? "paper: uncertain and its centre is inside the visible volume"
               : "paper: its centre is inside the visible volume and it was not seen",
           {{"volume", box_json(volume)}});
  }
}

ApplyResult SceneUpdater::State::apply_mode(const ModeChange& change) {
  ApplyResult result;
  Transaction transaction(store.db());
  if (change.source) {
    SourceState state = store.source_state(*change.source);
    if (state.mode != change.mode)
      result.switched.push_back({change.source, state.mode, change.mode});
    state.mode = change.mode;
    store.save_source_state(*change.source, state);
  } else {
    result.switched = switch_every_source(store, change.mode);
  }
  transaction.commit();
  return result;
}

ApplyResult SceneUpdater::State::apply_frame(const Frame& frame) {
  SourceState state = store.source_state(frame.source);
  ApplyResult result;
  result.source = frame.source;
  if (frame.mode && *frame.mode != state.mode) {
    result.switched.push_back({frame.source, state.mode, *frame.mode});
    state.mode = *frame.mode;
  }
  result.mode = state.mode;
  if (state.last_seq && frame.seq <= *state.last_seq) {
    // A replayed frame is skipped, but its mode field still states the stream's mode, so that
    // replaying a file ends in the mode the first pass ended in.
    if (!result.switched.empty()) store.save_source_state(frame.source, state);
    result.outcome = ApplyResult::Outcome::kDuplicate;
    return result;
  }
  state.last_seq = frame.seq;

  RevisionInfo info{"frame",
                    frame.source,
                    frame.seq,
                    frame.stamp,
                    state.mode,
                    frame.camera ? std::optional(camera_json(*frame.camera)) : std::nullopt,
                    static_cast<std::int64_t>(frame.detections.size())};
  try {
    RevisionWriter writer(store, info);
    const std::int64_t rev = writer.revision();
    std::vector<Encoded> detections = encode(frame.detections);
    std::vector<Decision> decisions =
        std::visit([&](const auto& rule) { return associate(detections, state.mode, rule); },
                   config.association);
    std::vector<bool> seen(nodes.size(), false);
    for (std::size_t d = 0; d < detections.size(); ++d) {
      const Encoded& e = detections[d];
      Decision& decision = decisions[d];
      const int index = static_cast<int>(d);
      // The figures behind an event; a sighting that changes nothing writes none.
      auto details = [&] {
        json figures = components_json(decision.components);
        figures["distance"] = decision.distance;
        figures["detection"] = box_json(e.detection.box);
        return figures;
      };
      const MatchScore score = match_score(decision.components);
      switch (decision.kind) {
        case Decision::Kind::kDrop: {
          writer.add_observation(index, e.detection, std::nullopt, "dropped", score);
          break;
        }
        case Decision::Kind::kReplace:
        case Decision::Kind::kSpawn: {
          // A spawn first takes the pending detection it confirms; a doubtful one with nothing
          // to confirm waits for its own confirmation.
          std::optional<Pending> confirmed;
          if (decision.kind == Decision::Kind::kSpawn) {
            if (std::optional<std::size_t> p = confirming(e)) {
              confirmed = std::move(pending[*p]);
              pending.erase(pending.begin() + static_cast<std::ptrdiff_t>(*p));
              confirmed->encoded.bind();
            } else if (needs_confirmation(e.detection)) {
              const std::int64_t observation =
                  writer.add_observation(index, e.detection, std::nullopt, "pending", score);
              pending.push_back({e, observation, rev, frame.seq});
              pending.back().encoded.bind();
              break;
            }
          }
          std::string reason;
          if (decision.kind == Decision::Kind::kReplace) {
            // The paper's move: the matched node leaves (uncertain if it went far) and a new one
            // takes the detection.
            Tracked& old = nodes[decision.node];
            const auto& paper = std::get<PaperAssociation>(config.association);  // its decision
            const bool far = decision.distance > paper.uncertain_distance;
            const std::string why =
                "paper: matched by " + describe(decision.components) +
                " but the boxes overlap by IoU " + fixed(iou(old.node.box, e.detection.box)) +
                " < " + fixed(paper.tracking_iou) + ", " + fixed(decision.distance) + " m away";
            seen[decision.node] = true;
            if (far) {
              old.node.state = NodeState::kUncertain;
              writer.update(old.node, {EventKind::kUncertain, why, std::nullopt, details()});
            } else {
              remove(writer, decision.node, why + "; replaced by a new node", details());
            }
            reason = "paper: replaces #" + std::to_string(old.node.id);
          } else if (decision.ambiguous_move) {
            Tracked& matched = nodes[decision.node];
            reason = "like #" + std::to_string(matched.node.id) + " " + fixed(decision.distance) +
                     " m away (" + describe(decision.components) + "), but so is #" +
                     std::to_string(*decision.best_other) + ": a new node, not a move";
            if (matched.node.state == NodeState::kPersistent) {
              matched.node.state = NodeState::kUncertain;
              writer.update(matched.node, {EventKind::kUncertain,
                                           "a look-alike was seen " + fixed(decision.distance) +
                                               " m away at seq " + std::to_string(frame.seq) +
                                               "; its place is doubtful",
                                           std::nullopt, details()});
            }
          } else if (decision.best_other) {
            reason = "no node matched; the best, #" + std::to_string(*decision.best_other) + " " +
                     fixed(decision.distance) + " m away, has " + describe(decision.components);
          } else {
            reason =
                "no node of layer " + std::string(to_string(e.layer)) + " at its place or like it";
          }
          if (confirmed) {
            const Detection& first = confirmed->encoded.detection;
            reason = "confirms the detection of seq " + std::to_string(confirmed->seq) +
                     (first.confidence ? " (confidence " + fixed(*first.confidence) + ")" : "") +
                     "; " + reason;
          }
          if (decision.link) {
            reason += "; #" + std::to_string(nodes[*decision.link].node.id) +
                      " may be it, moved: its place will tell";
          }
          std::int64_t observation =
              writer.add_observation(index, e.detection, std::nullopt, "spawn", score);
          Tracked tracked;
          tracked.node.layer = e.layer;
          if (confirmed) {
            observe(tracked, confirmed->encoded, confirmed->seq, confirmed->rev, nullptr);
          }
          observe(tracked, e, frame.seq, rev, nullptr);
          reparent(tracked);
          writer.spawn(tracked.node, {EventKind::kSpawn, reason, observation, details()});
          writer.resolve_observation(observation, tracked.node.id, "spawn");
          if (confirmed) {
            writer.resolve_observation(confirmed->observation, tracked.node.id, "spawn");
            write_aggregates(writer, tracked, confirmed->encoded, nullptr);
          }
          write_aggregates(writer, tracked, e, nullptr);
          if (decision.link) link_move(writer, nodes[*decision.link], tracked.node.id);
          nodes.push_back(std::move(tracked));
          file(nodes.size() - 1);
          seen.push_back(true);
          break;
        }
        case Decision::Kind::kUpdate:
        case Decision::Kind::kMove:
        case Decision::Kind::kRecover: {
          Tracked& tracked = nodes[decision.node];
          seen[decision.node] = true;
          const bool first_description = tracked.description.empty() && !e.description.empty();
          const Node before = tracked.node;
          const char* decided = decision.kind == Decision::Kind::kUpdate ? "update"
                                : decision.kind == Decision::Kind::kMove ? "move"
                                                                         : "recover";
          std::int64_t observation =
              writer.add_observation(index, e.detection, tracked.node.id, decided, score);
          observe(tracked, e, frame.seq, rev, &decision);
          tracked.node.state = NodeState::kPersistent;
          reparent(tracked);
          if (decision.kind == Decision::Kind::kUpdate && same_state(before, tracked.node)) {
            writer.sight(tracked.node);
          } else {
            EventRecord event{EventKind::kUpdate, "", observation, details()};
            if (decision.kind == Decision::Kind::kUpdate) {
              event.reason = "seen at its place, " + fixed(decision.distance) +
                             " m from its box: " + describe(decision.components);
            } else if (decision.kind == Decision::Kind::kMove) {
              event.kind = EventKind::kMove;
              event.reason = "moved " + fixed(decision.distance) +
                             " m: " + describe(decision.components) +
                             ", no other candidate as close";
              event.details["from"] = box_json(before.box);
            } else {
              event.kind = EventKind::kRecover;
              event.reason = std::string("seen again (it was ") + to_string(before.state) + "), " +
                             fixed(decision.distance) + " m from its box" +
                             (decision.far ? ", moved while unobserved: " : ": ") +
                             describe(decision.components);
              if (decision.far) event.details["from"] = box_json(before.box);
            }
            writer.update(tracked.node, event);
          }
          clear_misses(writer, tracked);
          link_move(writer, tracked, std::nullopt);  // seen: no longer a question
          file(decision.node);
          write_aggregates(writer, tracked, e, &decision);
          const bool young = rev - tracked.first_seen_rev <= config.reidentify.within;
          if ((first_description || young) && state.mode == Mode::kTracking &&
              config.reidentify.enabled) {
            const auto within =
                first_description ? std::nullopt : std::optional(config.reidentify.within);
            if (const auto old = same_object(decision.node, true, within)) {
              const std::string how = first_description
                                          ? "described for the first time"
                                          : "first seen " +
                                                std::to_string(tracked.first_seen_rev -
                                                               nodes[old->node].last_seen_rev) +
                                                " frames after it";
              merge_moved(writer, old->node, decision.node,
                          "removed when its place was seen empty; #" +
                              std::to_string(tracked.node.id) + ", " + how +
                              ", is like it: " + describe(old->components));
            }
          }
          break;
        }
      }
    }
    expire_pending(writer, frame, rev);
    if (state.mode == Mode::kTracking && frame.camera) {
      std::visit([&](const auto& rule) { prune(writer, frame, seen, rule); }, config.absence);
    }
    store.save_source_state(frame.source, state);
    writer.commit();
    result.outcome = ApplyResult::Outcome::kApplied;
    result.revision = rev;
    return result;
  } catch (...) {
    reload();  // a failed frame leaves the in-memory state as the database has it
    throw;
  }
}

ApplyResult SceneUpdater::State::apply_map(const MapUpdate& map) {
  auto find_named = [&](Layer layer, const std::string& name) -> Tracked* {
    for (Tracked& t : nodes) {
      if (live(t) && t.node.layer == layer && t.node.name == name) return &t;
    }
    return nullptr;
  };
  // The map's nodes that differ from what is stored; nothing differs: no revision.
  struct Change {
    Node node;
    bool is_new;
  };
  std::vector<Change> changes;
  auto consider = [&](Layer layer, const std::string& name, const std::string& label,
                      const Box& box) {
    Tracked* existing = find_named(layer, name);
    if (existing && existing->node.box == box && existing->node.label == label) return;
    Node node = existing ? existing->node : Node{};
    node.layer = layer;
    node.name = name;
    node.label = label;
    node.box = box;
    changes.push_back({node, existing == nullptr});
  };
  for (const Room& room : map.rooms) consider(Layer::kRoom, room.name, room.name, room.box);
  for (const MapSurface& surface : map.surfaces) {
    consider(Layer::kSupport, surface.name, surface.label, surface.box);
  }
  if (changes.empty()) return {};  // kUnchanged

  try {
    RevisionInfo info;
    info.kind = "map";
    RevisionWriter writer(store, info);
    for (Change& change : changes) {
      std::string what = std::string(change.node.layer == Layer::kRoom ? "room" : "surface") +
                         " \"" + *change.node.name + "\"";
      if (change.is_new) {
        writer.spawn(change.node, {EventKind::kMap, what + " added by the map", std::nullopt,
                                   box_json(change.node.box)});
        Tracked tracked;
        tracked.node = change.node;
        tracked.encode(attribute_memo);
        nodes.push_back(std::move(tracked));
        file(nodes.size() - 1);
      } else {
        writer.update(change.node, {EventKind::kMap, what + " replaced by the map", std::nullopt,
                                    box_json(change.node.box)});
        Tracked* existing = find_named(change.node.layer, *change.node.name);
        existing->node = change.node;
        existing->encode(attribute_memo);
        file(static_cast<std::size_t>(existing - nodes.data()));
      }
    }
    // New rooms or surfaces can change where every node belongs.
    const std::vector<Node> parents = live_parents();
    for (Tracked& t : nodes) {
      if (!live(t)) continue;
      std::optional<std::int64_t> parent = parent_for(t.node, parents, config.hierarchy);
      if (parent == t.node.parent_id) continue;
      t.node.parent_id = parent;
      writer.update(t.node, {EventKind::kReparent,
                             "the map changed where it belongs",
                             std::nullopt,
                             {{"parent", parent ? json(*parent) : json()}}});
    }
    writer.commit();
    ApplyResult result;
    result.outcome = ApplyResult::Outcome::kApplied;
    result.revision = writer.revision();
    return result;
  } catch (...) {
    reload();
    throw;
  }
}

SceneUpdater::SceneUpdater(Store& store, UpdateConfig config, SimilarityModels models)
    : state_(std::make_unique<State>(store, std::move(config), std::move(models))) {}

SceneUpdater::SceneUpdater(Store& store, UpdateConfig config)
    : SceneUpdater(store, config, SimilarityModels::from_config(config.models)) {}

SceneUpdater::~SceneUpdater() = default;

const UpdateConfig& SceneUpdater::config() const { return state_->config; }

ApplyResult SceneUpdater::apply(const InputLine& line) {
  return std::visit(
      [this](const auto& value) -> ApplyResult {
        using T = std::decay_t<decltype(value)>;
        if constexpr (std::is_same_v<T, Frame>) return state_->apply_frame(value);
        if constexpr (std::is_same_v<T, MapUpdate>) return state_->apply_map(value);
        if constexpr (std::is_same_v<T, ModeChange>) return state_->apply_mode(value);
      },
      line);
}

}  // namespace lost3dsg
